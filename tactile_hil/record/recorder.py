"""One SQLite file per run, written in batches so that the tick path never waits for a disk.

``record_*`` only append to bounded in-memory buffers (a full buffer drops its oldest
entry and counts it). ``flush()`` writes everything buffered in one transaction; the
daemon calls it at least once a second, so a ``kill -9`` loses at most the last second.
The file is in WAL mode: a committed transaction survives a crash of the process at any
point, and ``synchronous=FULL`` (the default) also survives a power cut, for the price
of one fsync per flush.

A failing disk (full, read-only, the file removed) never raises out of ``record_*`` or
``flush()``: the batch stays in memory (bounded, oldest dropped and counted), a structlog
warning names the error once per streak, and the next flush retries, reconnecting (and
recreating the file with its run row, if it was removed). ``stats`` shows the counts.

Threads: ``record_*`` may run on the event loop while ``flush()`` runs in a worker thread
(``asyncio.to_thread``, see :func:`flush_forever`): buffers are deques, whose append and
popleft are atomic, and each counter has one writer.

Schema: tactile_hil/record/schema.py, documented in docs/recording.md; the SQL that opens
the file and writes a batch: tactile_hil/record/sqlfile.py.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import sqlite3
import threading
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import structlog

from tactile_hil.model import Telemetry, TickRecord
from tactile_hil.record.sqlfile import open_run_file, run_row, write_batch

log = structlog.get_logger(__name__)

T = TypeVar("T")

# 60 s of ticks at 100 Hz, of telemetry at 50 Hz: what an outage of a minute may hold.
DEFAULT_MAX_BUFFER = 6000
# The daemon's flush period: a kill -9 loses at most this much (plus one flush's duration).
FLUSH_PERIOD_S = 0.5


@dataclass(frozen=True, slots=True)
class RecorderStats:
    """Counters since the recorder opened.

    ``rows_written``: ticks, telemetry samples and events committed (a tick counts once,
    with its flc, tactor and limit rows). ``rows_dropped``: entries discarded because a
    buffer was full or the recorder was closed. ``errors``: failed opens and flushes.
    """

    rows_written: int
    rows_dropped: int
    errors: int
    last_error: str
    buffered: int
    flushes: int
    reopens: int
    failing: bool = False  # the last flush failed; the next one retries
    closed: bool = False

    @property
    def incomplete(self) -> str | None:
        """Why the file lacks rows that were recorded, or None if it holds them all so far.

        Buffered rows count only once closed (then they are never written) or while
        flushes fail; errors a later flush recovered from cost nothing.
        """
        lost = []
        if self.rows_dropped:
            lost.append(f"{self.rows_dropped} rows dropped")
        if self.buffered and self.closed:
            lost.append(f"{self.buffered} rows never written")
        elif self.buffered and self.failing:
            lost.append(f"{self.buffered} rows waiting while writes fail")
        if self.reopens:
            lost.append(f"file removed or replaced {self.reopens} times")
        if not lost:
            return None
        if self.errors:
            lost.append(f"{self.errors} write errors, last: {self.last_error}")
        return "; ".join(lost)


@dataclass(frozen=True, slots=True)
class _Event:
    t_s: float
    kind: str
    detail_json: str


class Recorder:
    """Buffered writer of one run file. Create it with :meth:`open`."""

    def __init__(self, path: Path, meta: dict[str, Any], max_buffer: int, synchronous: str) -> None:
        self.path = path
        self._run_row = run_row(meta)
        self._max = max_buffer
        self._sync = synchronous
        self._ticks: deque[TickRecord] = deque()
        self._tels: deque[tuple[float, Telemetry]] = deque()
        self._events: deque[_Event] = deque()
        # Drained but not yet committed (written by flush only, under the lock).
        self._pend_ticks: list[TickRecord] = []
        self._pend_tels: list[tuple[float, Telemetry]] = []
        self._pend_events: list[_Event] = []
        self._lock = threading.Lock()
        self._conn: sqlite3.Connection | None = None
        self._file_id: tuple[int, int] | None = None
        self._limit_ids: dict[str, int] = {}
        self._next_tick_id = 1
        self._closed = False
        self._failing = False
        # One writer each: the record_* side, and the flush side.
        self._dropped_record = 0
        self._dropped_flush = 0
        self._written = 0
        self._errors = 0
        self._last_error = ""
        self._flushes = 0
        self._reopens = 0

    @classmethod
    def open(
        cls,
        path: Path,
        meta: dict[str, Any],
        *,
        max_buffer: int = DEFAULT_MAX_BUFFER,
        synchronous: str = "FULL",
    ) -> Recorder:
        """Create the run file ``path`` (and its parent folders) and write its run row.

        ``meta`` keys ``aircraft``, ``scenario``, ``source`` (str), ``config`` (any JSON
        value: the configuration snapshot), ``versions`` (dict; the default names this
        package, Python, SQLite and numpy) and ``started_wall_s`` (default: now) fill the
        run table's columns; other keys go to its ``meta_json``. Values that JSON cannot
        hold are stored as their str().

        Raises FileExistsError if ``path`` exists (one file per run: see :func:`run_path`).
        If the file cannot be created (read-only or full disk), the recorder is still
        returned: the error is logged and counted and each flush tries again.
        """
        if path.exists():
            raise FileExistsError(f"{path}: a recording already exists there")
        if synchronous.upper() not in ("OFF", "NORMAL", "FULL", "EXTRA"):
            raise ValueError(f"synchronous must be OFF, NORMAL, FULL or EXTRA: {synchronous}")
        rec = cls(path, meta, max_buffer, synchronous.upper())
        with rec._lock:
            try:
                rec._connect()
            except (sqlite3.Error, OSError) as exc:
                rec._failed(exc)
        return rec

    # --- hot path -------------------------------------------------------------------

    def record_tick(self, rec: TickRecord) -> None:
        """Buffer one tick. Never raises, never blocks on I/O."""
        self._append(self._ticks, rec)

    def record_telemetry(self, t_s: float, tel: Telemetry) -> None:
        """Buffer one telemetry sample received at ``t_s`` on the tick clock.

        The tick clock is TickRecord.t_s (sim time; the plots' time axis): stamp a sample
        with the t_s of the newest tick when it arrived, so exports can align the two.
        """
        self._append(self._tels, (t_s, tel))

    def record_event(self, t_s: float, kind: str, detail: dict[str, Any]) -> None:
        """Buffer one event at ``t_s`` on the tick clock (see :meth:`record_telemetry`).

        ``kind`` is e.g. ``link_up``, ``link_stale``, ``link_lost``, ``reconnect``,
        ``armed``, ``tripped``, ``sim_stale``, ``sim_fresh``, ``config_reloaded``.
        ``detail`` is stored as JSON (unserialisable values as their str()).
        """
        self._append(self._events, _Event(t_s, kind, json.dumps(detail, default=str)))

    def _append(self, buf: deque[T], item: T) -> None:
        if self._closed:
            self._dropped_record += 1
            return
        if len(buf) >= self._max:
            try:
                buf.popleft()
            except IndexError:  # a concurrent flush drained it meanwhile
                pass
            else:
                self._dropped_record += 1
        buf.append(item)

    # --- flushing -------------------------------------------------------------------

    def flush(self) -> None:
        """Commit everything buffered in one transaction. Never raises.

        On failure the batch is kept (at most ``max_buffer`` entries per kind, oldest
        dropped and counted) and retried at the next flush.
        """
        with self._lock:
            self._flush_locked()

    def close(self) -> None:
        """Flush, then close the file. Entries recorded after close are dropped and counted."""
        with self._lock:
            if self._closed:
                return
            self._flush_locked()
            self._closed = True
            self._disconnect()

    def discard(self) -> None:
        """Close and delete the file (a run that never started leaves no recording)."""
        self.close()
        for suffix in ("", "-wal", "-shm", "-journal"):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(f"{self.path}{suffix}")

    @property
    def durability(self) -> str | None:
        """The open file's ``PRAGMA synchronous`` as SQLite reports it (``"FULL"``: a flush
        survives a power cut), None while no file is open. Read from the connection, not
        from the setting asked for."""
        with self._lock:
            if self._conn is None:
                return None
            level = self._conn.execute("PRAGMA synchronous").fetchone()[0]
        return ("OFF", "NORMAL", "FULL", "EXTRA")[level]

    @property
    def buffered(self) -> int:
        """Entries not committed yet (buffered or pending a retry): RecorderStats.buffered,
        without building the whole snapshot."""
        return (
            len(self._ticks)
            + len(self._tels)
            + len(self._events)
            + len(self._pend_ticks)
            + len(self._pend_tels)
            + len(self._pend_events)
        )

    @property
    def stats(self) -> RecorderStats:
        return RecorderStats(
            rows_written=self._written,
            rows_dropped=self._dropped_record + self._dropped_flush,
            errors=self._errors,
            last_error=self._last_error,
            buffered=self.buffered,
            flushes=self._flushes,
            reopens=self._reopens,
            failing=self._failing,
            closed=self._closed,
        )

    def _flush_locked(self) -> None:
        if self._closed:
            return
        self._pend_ticks += _drain(self._ticks)
        self._pend_tels += _drain(self._tels)
        self._pend_events += _drain(self._events)
        if not (self._pend_ticks or self._pend_tels or self._pend_events):
            return
        try:
            self._check_file()
            if self._conn is None:
                self._connect()
            assert self._conn is not None
            self._write(self._conn)
        except (sqlite3.Error, OSError) as exc:
            self._disconnect()
            self._failed(exc)
            self._dropped_flush += _trim(self._pend_ticks, self._max)
            self._dropped_flush += _trim(self._pend_tels, self._max)
            self._dropped_flush += _trim(self._pend_events, self._max)
            return
        self._flushes += 1
        if self._failing:
            self._failing = False
            log.info("recording.recovered", path=str(self.path), errors=self._errors,
                     dropped=self._dropped_record + self._dropped_flush)  # fmt: skip

    def _write(self, conn: sqlite3.Connection) -> None:
        ticks, tels, events = self._pend_ticks, self._pend_tels, self._pend_events
        first_id = self._next_tick_id
        rows = [(e.t_s, e.kind, e.detail_json) for e in events]
        new_limits = write_batch(conn, first_id, ticks, tels, rows, self._limit_ids)
        # Only a committed batch advances the ids and forgets its entries.
        self._limit_ids.update(new_limits)
        self._next_tick_id = first_id + len(ticks)
        self._written += len(ticks) + len(tels) + len(events)
        ticks.clear()
        tels.clear()
        events.clear()

    # --- the file -------------------------------------------------------------------

    def _connect(self) -> None:
        """Open (creating if needed, 0600 in 0700 folders) the file, its schema and its
        run row."""
        opened = open_run_file(self.path, self._sync, self._run_row)
        self._limit_ids = opened.limit_ids
        self._next_tick_id = max(self._next_tick_id, opened.last_tick_id + 1)
        self._conn = opened.conn
        self._file_id = opened.file_id

    def _check_file(self) -> None:
        """Notice a run file removed or replaced under an open connection.

        Writes to an unlinked file succeed and vanish, so this is the only way to know.
        The lost file's rows are gone; the next connect recreates the file.
        """
        if self._conn is None or self._file_id is None:
            return
        try:
            st = os.stat(self.path)
            same = (st.st_dev, st.st_ino) == self._file_id
        except FileNotFoundError:
            same = False
        if not same:
            self._disconnect()
            self._reopens += 1
            self._failed(FileNotFoundError(f"{self.path} was removed or replaced; recreating"))

    def _disconnect(self) -> None:
        if self._conn is not None:
            with contextlib.suppress(sqlite3.Error):
                self._conn.close()
            self._conn = None
            self._file_id = None

    def _failed(self, exc: BaseException) -> None:
        message = f"{type(exc).__name__}: {exc}"
        self._errors += 1
        if not self._failing or message != self._last_error:
            log.warning("recording.write_failed", path=str(self.path), error=message,
                        buffered=self.buffered)  # fmt: skip
        self._failing = True
        self._last_error = message


def _drain(buf: deque[T]) -> list[T]:
    out: list[T] = []
    try:
        while True:
            out.append(buf.popleft())
    except IndexError:
        return out


def _trim(items: list[T], limit: int) -> int:
    """Drop the oldest entries beyond ``limit``; return how many were dropped."""
    excess = len(items) - limit
    if excess <= 0:
        return 0
    del items[:excess]
    return excess


def run_path(state_dir: Path, started_wall_s: float, aircraft: str) -> Path:
    """``<state_dir>/runs/<UTC start, ISO basic>-<aircraft>.sqlite``: sortable, one per run."""
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime(started_wall_s))
    return state_dir / "runs" / f"{stamp}-{aircraft or 'run'}.sqlite"


async def flush_forever(recorder: Recorder, period_s: float = FLUSH_PERIOD_S) -> None:
    """Flush ``recorder`` every ``period_s`` in a worker thread until cancelled.

    Run it as an owned task; after cancelling it, call ``recorder.close()``.
    """
    while True:
        await asyncio.sleep(period_s)
        await asyncio.to_thread(recorder.flush)
