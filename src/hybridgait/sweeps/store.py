"""The sweep table: one SQLite file, one row per sample, written as chunks finish.

Why SQLite (standard library ``sqlite3``) and not Parquet: a sweep appends small batches of
rows for hours and may be killed at any instant. SQLite commits each batch atomically (one
transaction per finished chunk, write-ahead log), so a kill loses at most the chunks in
flight and never leaves a half-written row or a corrupt file; ``idx`` is the primary key,
so a sample can never be stored twice; "what is missing" is one query. Parquet files are
immutable once written: appending means many part files plus a compaction step, and it
would add pyarrow as a dependency. The table is tidy (one column per axis key and per
metric) and reads directly into pandas (``pandas.read_sql("select * from samples", con)``),
or through ``read_table`` here without pandas.

Tables: ``samples`` (the rows), ``meta`` (``spec_hash``, the canonical spec, the basin
centre, ...), ``runs`` (one row per invocation: workers, executor, path, rows computed,
wall time), so a sweep's history is in the same file as its results.
"""

import json
import sqlite3
import time
from pathlib import Path

from .evaluate import METRIC_COLUMNS
from .spec import SweepError

TABLE_FILE = "sweep.sqlite"


def _q(name):
    return '"' + name.replace('"', '""') + '"'


class SweepStore:
    def __init__(self, folder, spec):
        self.path = Path(folder) / TABLE_FILE
        self.con = sqlite3.connect(self.path, timeout=60)
        self.con.execute("PRAGMA journal_mode=WAL")
        self.con.execute("PRAGMA synchronous=NORMAL")
        self.keys = spec.keys
        with self.con:
            self.con.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
            stored = self.get_meta("spec_hash")
            if stored is not None and stored != spec.spec_hash:
                raise SweepError(
                    f"{self.path} holds sweep {self.get_meta('name')!r} with spec_hash {stored}, but this sweep "
                    f"({spec.name!r}) has spec_hash {spec.spec_hash}: a changed spec would mix two sweeps in one "
                    f"table. Use another --out folder, or delete {self.path} to start over.")
            cols = ["idx INTEGER PRIMARY KEY"] + [f"{_q(k)}" for k in self.keys] + \
                   [f"{c} {t}" for c, t in METRIC_COLUMNS]
            self.con.execute(f"CREATE TABLE IF NOT EXISTS samples ({', '.join(cols)})")
            present = {r[1] for r in self.con.execute("PRAGMA table_info(samples)")}
            for c, t in METRIC_COLUMNS:      # a table from an earlier version: its rows lack the new metrics
                if c not in present:
                    self.con.execute(f"ALTER TABLE samples ADD COLUMN {c} {t}")
            self.con.execute("CREATE TABLE IF NOT EXISTS runs (run INTEGER PRIMARY KEY, started REAL, "
                             "finished REAL, workers INTEGER, executor TEXT, path TEXT, chunk_size INTEGER, "
                             "computed INTEGER, wall_s REAL)")
            if stored is None:
                self.set_meta("spec_hash", spec.spec_hash)
                self.set_meta("name", spec.name)
                self.set_meta("spec", spec.text)
                self.set_meta("keys", json.dumps(self.keys))
                self.set_meta("total", str(len(spec)))
                self.set_meta("steps", str(spec.steps))
        self.columns = ["idx"] + self.keys + [c for c, _ in METRIC_COLUMNS]
        self._insert = (f"INSERT OR IGNORE INTO samples ({', '.join(_q(c) for c in self.columns)}) "
                        f"VALUES ({', '.join('?' * len(self.columns))})")

    def get_meta(self, key):
        row = self.con.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else row[0]

    def set_meta(self, key, value):
        self.con.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, value))

    def done(self):
        return {r[0] for r in self.con.execute("SELECT idx FROM samples")}

    def count(self):
        return self.con.execute("SELECT COUNT(*) FROM samples").fetchone()[0]

    def write(self, rows, run=None):
        """Insert a finished chunk in one transaction (with the run's count); returns the number
        of new rows."""
        values = [tuple(json.dumps(r.get(c)) if isinstance(r.get(c), (list, tuple)) else r.get(c)
                        for c in self.columns) for r in rows]
        with self.con:
            before = self.con.total_changes
            self.con.executemany(self._insert, values)
            added = self.con.total_changes - before
            if run is not None:
                self.con.execute("UPDATE runs SET computed = computed + ? WHERE run = ?", (added, run))
            return added

    def start_run(self, workers, executor, path, chunk_size):
        with self.con:
            cur = self.con.execute("INSERT INTO runs (started, workers, executor, path, chunk_size, computed) "
                                   "VALUES (?, ?, ?, ?, ?, 0)", (time.time(), workers, executor, path, chunk_size))
        return cur.lastrowid

    def finish_run(self, run, computed, wall_s, path):
        with self.con:
            self.con.execute("UPDATE runs SET finished = ?, computed = ?, wall_s = ?, path = ? WHERE run = ?",
                             (time.time(), computed, wall_s, path, run))

    def close(self):
        self.con.close()


def read_table(folder_or_file):
    """``(columns, rows)`` of a sweep table, rows ordered by ``idx``; plain Python values."""
    path = Path(folder_or_file)
    if path.is_dir():
        path = path / TABLE_FILE
    if not path.is_file():
        raise SweepError(f"no sweep table at {path}")
    con = sqlite3.connect(path)
    try:
        cur = con.execute("SELECT * FROM samples ORDER BY idx")
        columns = [d[0] for d in cur.description]
        return columns, cur.fetchall()
    finally:
        con.close()


def read_meta(folder_or_file):
    path = Path(folder_or_file)
    if path.is_dir():
        path = path / TABLE_FILE
    con = sqlite3.connect(path)
    try:
        return dict(con.execute("SELECT key, value FROM meta").fetchall())
    finally:
        con.close()
