"""The recording's SQLite schema and the conversion of model values into its rows.

Pure: no database, no clock. The recorder runs these at flush time, the reader and the
exporter use the column lists. docs/recording.md documents every table and column.

Column names come from the model's field names (a field added to AircraftState or
FlightData with a default becomes a new column in new recordings), with a prefix per
source: ``state_`` (AircraftState), ``flight_`` (FlightData), ``env_`` (EnvelopeStatus),
``in_`` / ``out_`` (FlcInputs / FlcOutput). NaN is stored as NULL (SQLite has no NaN) and
read back as NaN; +-inf (a margin of a limit that does not bind) is stored as is.
"""

from __future__ import annotations

import dataclasses
import operator
import struct
from collections.abc import Callable
from typing import Any

from tactile_hil.model import (
    NUM_TACTORS,
    AircraftState,
    FlcInputs,
    FlcOutput,
    FlightData,
    LimitStatus,
    Telemetry,
    TickRecord,
)

SCHEMA_VERSION = 2  # 2: limit samples packed one row per tick

# `from __future__ import annotations` makes field types strings; these are the scalar ones.
_SQL_TYPES = {"float": "REAL", "int": "INTEGER", "bool": "INTEGER", "str": "TEXT"}


def scalar_fields(cls: type[Any], exclude: frozenset[str] = frozenset()) -> tuple[str, ...]:
    """Names of the fields of dataclass ``cls`` that hold one float, int, bool or str."""
    return tuple(
        f.name
        for f in dataclasses.fields(cls)
        if isinstance(f.type, str) and f.type in _SQL_TYPES and f.name not in exclude
    )


def _sql_type(cls: type[Any], name: str) -> str:
    for f in dataclasses.fields(cls):
        if f.name == name:
            return _SQL_TYPES[str(f.type)]
    raise KeyError(name)


def _getter(names: tuple[str, ...]) -> Callable[[object], tuple[Any, ...]]:
    """A fast getter that always returns a tuple (operator.attrgetter does not for one name)."""
    get = operator.attrgetter(*names)
    if len(names) == 1:
        return lambda obj: (get(obj),)
    return get


# The tick's own time is TickRecord.t_s; the copies in the state and flight data are the same.
STATE_FIELDS = scalar_fields(AircraftState, frozenset({"t_s"}))
FLIGHT_FIELDS = scalar_fields(FlightData, frozenset({"t_s"}))
ENV_FIELDS = ("gamma_prox", "pitch_prox", "bank_prox", "envelope_prox", "binding")
FLC_IN_FIELDS = scalar_fields(FlcInputs)
FLC_OUT_FIELDS = scalar_fields(FlcOutput)
TELEMETRY_FIELDS = scalar_fields(Telemetry)

TICK_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t_s", "REAL"),
    ("wall_s", "REAL"),
    *((f"state_{n}", _sql_type(AircraftState, n)) for n in STATE_FIELDS),
    ("state_bad", "TEXT"),  # comma-separated names the source flagged as invalid
    *((f"flight_{n}", _sql_type(FlightData, n)) for n in FLIGHT_FIELDS),
    ("flight_stale_fields", "TEXT"),  # comma-separated
    ("env_gamma_prox", "REAL"),
    ("env_pitch_prox", "REAL"),
    ("env_bank_prox", "REAL"),
    ("env_envelope_prox", "REAL"),
    ("env_binding", "TEXT"),
)
FLC_COLUMNS: tuple[tuple[str, str], ...] = (
    *((f"in_{n}", _sql_type(FlcInputs, n)) for n in FLC_IN_FIELDS),
    *((f"out_{n}", _sql_type(FlcOutput, n)) for n in FLC_OUT_FIELDS),
)
TACTOR_COLUMNS: tuple[tuple[str, str], ...] = (
    ("cue", "TEXT"),
    *(
        col
        for i in range(1, NUM_TACTORS + 1)
        for col in ((f"t{i}_hz", "REAL"), (f"t{i}_on_ms", "INTEGER"), (f"t{i}_off_ms", "INTEGER"))
    ),
)
TELEMETRY_COLUMNS: tuple[tuple[str, str], ...] = (
    ("t_s", "REAL"),
    *((n, _sql_type(Telemetry, n)) for n in TELEMETRY_FIELDS),
    *((f"speed{i}_rad_s", "REAL") for i in range(1, NUM_TACTORS + 1)),
    *((f"drive{i}_v", "REAL") for i in range(1, NUM_TACTORS + 1)),
)
# The fields packed for each limit in limit_sample.samples, in order (see limit_samples).
LIMIT_SAMPLE_FIELDS = ("limit_id", "limit_value", "value", "margin", "proximity", "binds")
RUN_COLUMNS: tuple[tuple[str, str], ...] = (
    ("schema_version", "INTEGER"),
    ("started_wall_s", "REAL"),
    ("aircraft", "TEXT"),
    ("scenario", "TEXT"),
    ("source", "TEXT"),
    ("config_json", "TEXT"),
    ("versions_json", "TEXT"),
    ("meta_json", "TEXT"),  # every other key of the meta dict given to Recorder.open
)


def _cols(columns: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{name} {sql}" for name, sql in columns)


DDL = f"""
CREATE TABLE IF NOT EXISTS run (id INTEGER PRIMARY KEY CHECK (id = 1), {_cols(RUN_COLUMNS)});
CREATE TABLE IF NOT EXISTS tick (id INTEGER PRIMARY KEY, {_cols(TICK_COLUMNS)});
CREATE TABLE IF NOT EXISTS flc (tick_id INTEGER PRIMARY KEY, {_cols(FLC_COLUMNS)});
CREATE TABLE IF NOT EXISTS tactor (tick_id INTEGER PRIMARY KEY, {_cols(TACTOR_COLUMNS)});
CREATE TABLE IF NOT EXISTS limit_def (id INTEGER PRIMARY KEY, name TEXT UNIQUE NOT NULL,
    unit TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS limit_sample (tick_id INTEGER PRIMARY KEY, samples BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS telemetry (id INTEGER PRIMARY KEY, {_cols(TELEMETRY_COLUMNS)});
CREATE TABLE IF NOT EXISTS event (id INTEGER PRIMARY KEY, t_s REAL NOT NULL, kind TEXT NOT NULL,
    detail_json TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS event_kind ON event (kind, t_s);
"""


def insert_sql(table: str, columns: tuple[tuple[str, str], ...], key: str | None) -> str:
    names = ([key] if key else []) + [name for name, _ in columns]
    marks = ", ".join("?" * len(names))
    return f"INSERT INTO {table} ({', '.join(names)}) VALUES ({marks})"


INSERT_TICK = insert_sql("tick", TICK_COLUMNS, "id")
INSERT_FLC = insert_sql("flc", FLC_COLUMNS, "tick_id")
INSERT_TACTOR = insert_sql("tactor", TACTOR_COLUMNS, "tick_id")
INSERT_LIMIT = "INSERT INTO limit_sample (tick_id, samples) VALUES (?, ?)"
INSERT_LIMIT_DEF = "INSERT INTO limit_def (id, name, unit) VALUES (?, ?, ?)"
INSERT_TELEMETRY = insert_sql("telemetry", TELEMETRY_COLUMNS, None)
INSERT_EVENT = "INSERT INTO event (t_s, kind, detail_json) VALUES (?, ?, ?)"
INSERT_RUN = insert_sql("run", RUN_COLUMNS, "id")

_state = _getter(STATE_FIELDS)
_flight = _getter(FLIGHT_FIELDS)
_env = _getter(ENV_FIELDS)
_flc_in = _getter(FLC_IN_FIELDS)
_flc_out = _getter(FLC_OUT_FIELDS)
_telemetry = _getter(TELEMETRY_FIELDS)


def tick_row(tick_id: int, rec: TickRecord) -> tuple[Any, ...]:
    return (
        tick_id,
        rec.t_s,
        rec.wall_s,
        *_state(rec.state),
        ",".join(sorted(rec.state.bad)),
        *_flight(rec.flight),
        ",".join(rec.flight.stale_fields),
        *_env(rec.envelope),
    )


def flc_row(tick_id: int, rec: TickRecord) -> tuple[Any, ...]:
    return (tick_id, *_flc_in(rec.flc_in), *_flc_out(rec.flc_out))


def tactor_row(tick_id: int, rec: TickRecord) -> tuple[Any, ...]:
    row: list[Any] = [tick_id, rec.frame.cue.value]
    for cmd in rec.frame.tactors:
        row += (cmd.frequency_hz, cmd.on_ms, cmd.off_ms)
    return tuple(row)


def limit_samples(ids: list[int], items: tuple[LimitStatus, ...]) -> bytes:
    """One tick's limits as one BLOB: per limit the LIMIT_SAMPLE_FIELDS as little-endian
    float64 (NaN kept). One row per tick instead of one per limit: eight B-tree inserts
    per tick cost the recorder more than the rest of the tick together."""
    values: list[float] = []
    for limit_id, item in zip(ids, items, strict=True):
        values += (limit_id, item.limit, item.value, item.margin, item.proximity, item.binds)
    return struct.pack(f"<{len(values)}d", *values)


def _padded(values: tuple[float, ...]) -> tuple[float | None, ...]:
    """Exactly NUM_TACTORS values: a short tuple is padded with NULL, a long one cut."""
    out: tuple[float | None, ...] = tuple(values[:NUM_TACTORS])
    return out + (None,) * (NUM_TACTORS - len(out))


def telemetry_row(t_s: float, tel: Telemetry) -> tuple[Any, ...]:
    return (t_s, *_telemetry(tel), *_padded(tel.speeds_rad_s), *_padded(tel.drive_v))
