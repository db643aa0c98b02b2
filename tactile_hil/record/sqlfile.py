"""The run file's SQL: open it (WAL, schema, run row) and write one batch in a transaction.

Called by tactile_hil.record.recorder from its flush thread; every function here either
completes or leaves the file as the last committed transaction left it.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import sqlite3
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import tactile_hil
from tactile_hil.model import Telemetry, TickRecord
from tactile_hil.private_files import create_private
from tactile_hil.record import schema


@dataclass(frozen=True, slots=True)
class OpenFile:
    conn: sqlite3.Connection
    limit_ids: dict[str, int]  # limit name -> its limit_def id
    last_tick_id: int  # 0 in a new file
    file_id: tuple[int, int]  # (st_dev, st_ino): notices the file replaced


def open_run_file(path: Path, synchronous: str, run: tuple[Any, ...]) -> OpenFile:
    """Open (creating if needed, 0600 in 0700 folders) ``path``, its schema and its run row."""
    create_private(path)
    conn = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
    try:
        mode = conn.execute("PRAGMA journal_mode=WAL").fetchone()[0]
        if mode != "wal":
            raise sqlite3.OperationalError(f"journal_mode is {mode}, not wal")
        conn.execute(f"PRAGMA synchronous={synchronous}")
        conn.execute("BEGIN IMMEDIATE")
        try:
            for statement in schema.DDL.split(";"):
                if statement.strip():
                    conn.execute(statement)
            conn.execute(f"PRAGMA user_version={schema.SCHEMA_VERSION}")
            if conn.execute("SELECT COUNT(*) FROM run").fetchone()[0] == 0:
                conn.execute(schema.INSERT_RUN, run)
            conn.execute("COMMIT")
        except BaseException:
            rollback(conn)
            raise
        limit_ids = dict(conn.execute("SELECT name, id FROM limit_def"))
        top = conn.execute("SELECT MAX(id) FROM tick").fetchone()[0]
        st = os.stat(path)
    except BaseException:
        conn.close()
        raise
    return OpenFile(conn, limit_ids, top or 0, (st.st_dev, st.st_ino))


def write_batch(
    conn: sqlite3.Connection,
    first_id: int,
    ticks: Sequence[TickRecord],
    tels: Sequence[tuple[float, Telemetry]],
    events: Sequence[tuple[float, str, str]],
    limit_ids: dict[str, int],
) -> dict[str, int]:
    """Insert one batch in one transaction, ticks numbered from ``first_id``; the limit
    names it saw first (name -> new id). Raises sqlite3.Error after a rollback."""
    new_limits: dict[str, int] = {}
    tick_rows, flc_rows, tactor_rows, limit_rows = [], [], [], []
    def_rows: list[tuple[int, str, str]] = []
    for tick_id, rec in enumerate(ticks, start=first_id):
        tick_rows.append(schema.tick_row(tick_id, rec))
        flc_rows.append(schema.flc_row(tick_id, rec))
        tactor_rows.append(schema.tactor_row(tick_id, rec))
        ids = []
        for item in rec.envelope.limits:
            limit_id = limit_ids.get(item.name) or new_limits.get(item.name)
            if limit_id is None:
                limit_id = len(limit_ids) + len(new_limits) + 1
                new_limits[item.name] = limit_id
                def_rows.append((limit_id, item.name, item.unit))
            ids.append(limit_id)
        limit_rows.append((tick_id, schema.limit_samples(ids, rec.envelope.limits)))
    conn.execute("BEGIN IMMEDIATE")
    try:
        conn.executemany(schema.INSERT_LIMIT_DEF, def_rows)
        conn.executemany(schema.INSERT_TICK, tick_rows)
        conn.executemany(schema.INSERT_FLC, flc_rows)
        conn.executemany(schema.INSERT_TACTOR, tactor_rows)
        conn.executemany(schema.INSERT_LIMIT, limit_rows)
        conn.executemany(schema.INSERT_TELEMETRY, [schema.telemetry_row(t, tel) for t, tel in tels])
        conn.executemany(schema.INSERT_EVENT, events)
        conn.execute("COMMIT")
    except BaseException:
        rollback(conn)
        raise
    return new_limits


def rollback(conn: sqlite3.Connection) -> None:
    # An error may have ended the transaction already (SQLite rolls back on a full disk).
    with contextlib.suppress(sqlite3.Error):
        conn.execute("ROLLBACK")


def run_row(meta: dict[str, Any]) -> tuple[Any, ...]:
    """The run table's one row from the recording's ``meta``."""
    known = {"aircraft", "scenario", "source", "config", "versions", "started_wall_s"}
    versions = meta.get("versions") or {
        "tactile_hil": tactile_hil.__version__,
        "python": platform.python_version(),
        "sqlite": sqlite3.sqlite_version,
        "numpy": np.__version__,
    }
    return (
        1,
        schema.SCHEMA_VERSION,
        float(meta.get("started_wall_s", time.time())),
        str(meta.get("aircraft", "")),
        str(meta.get("scenario", "")),
        str(meta.get("source", "")),
        json.dumps(meta.get("config"), default=str),
        json.dumps(versions, default=str),
        json.dumps({k: v for k, v in meta.items() if k not in known}, default=str),
    )
