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

import numpy as np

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

    def done_mask(self, total):
        """A boolean array over the sweep's ``total`` samples: true where the row is stored."""
        mask = np.zeros(total, bool)
        mask[np.fromiter((r[0] for r in self.con.execute("SELECT idx FROM samples")), np.int64)] = True
        return mask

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


def _connect(folder_or_file):
    path = Path(folder_or_file)
    if path.is_dir():
        path = path / TABLE_FILE
    if not path.is_file():
        raise SweepError(f"no sweep table at {path}")
    return sqlite3.connect(path)


def read_table(folder_or_file):
    """``(columns, rows)`` of a sweep table, rows ordered by ``idx``; plain Python values."""
    con = _connect(folder_or_file)
    try:
        cur = con.execute("SELECT * FROM samples ORDER BY idx")
        columns = [d[0] for d in cur.description]
        return columns, cur.fetchall()
    finally:
        con.close()


#: a sample's category in the pictures: its status where it walked, else how it failed
CATEGORY = "CASE WHEN status IN ('converged', 'walked') THEN status ELSE outcome END"


def read_cells(folder_or_file, keys, metrics=()):
    """The table grouped by the columns ``keys`` (the axes a picture draws), counted by SQLite
    so that a million rows are never held in Python: ``{"keys": [values, ...], "samples",
    "category", "inside", <metric>: [...]}``, one entry per group of ``keys`` values in order of
    its first sample: its ``samples`` (rows), ``category`` (the most frequent of its samples'
    ``CATEGORY``; a tie goes to the one whose first sample comes first, as
    ``collections.Counter`` over the rows in order would), ``inside`` (the share converged) and
    the mean of each of ``metrics`` over its non-null values (NaN where none)."""
    con = _connect(folder_or_file)
    group = "".join(f"{_q(k)}, " for k in keys)
    sums = "".join(f", SUM({_q(m)}), COUNT({_q(m)})" for m in metrics)
    try:
        rows = con.execute(f"SELECT {group}{CATEGORY} AS category, COUNT(*), MIN(idx), SUM(status = 'converged')"
                           f"{sums} FROM samples GROUP BY {group}category").fetchall()
    finally:
        con.close()
    k = len(keys)
    cells = {}
    for r in rows:
        cell = cells.setdefault(r[:k], {"first": r[k + 2], "best": None, "n": 0, "inside": 0,
                                        "sums": [0.0] * len(metrics), "counts": [0] * len(metrics)})
        cell["first"] = min(cell["first"], r[k + 2])
        cell["n"] += r[k + 1]
        cell["inside"] += r[k + 3]
        if cell["best"] is None or (-r[k + 1], r[k + 2]) < (-cell["best"][1], cell["best"][2]):
            cell["best"] = (r[k], r[k + 1], r[k + 2])
        for j in range(len(metrics)):
            if r[k + 5 + 2 * j]:
                cell["sums"][j] += r[k + 4 + 2 * j]
                cell["counts"][j] += r[k + 5 + 2 * j]
    ordered = sorted(cells.items(), key=lambda item: item[1]["first"])
    out = {"keys": [key for key, _ in ordered], "samples": [c["n"] for _, c in ordered],
           "category": [c["best"][0] for _, c in ordered], "inside": [c["inside"] / c["n"] for _, c in ordered]}
    for j, m in enumerate(metrics):
        out[m] = [c["sums"][j] / c["counts"][j] if c["counts"][j] else float("nan") for _, c in ordered]
    return out


def count_by(folder_or_file, column):
    """``{value: rows}`` of one column of the table."""
    con = _connect(folder_or_file)
    try:
        return dict(con.execute(f"SELECT {_q(column)}, COUNT(*) FROM samples GROUP BY {_q(column)}").fetchall())
    finally:
        con.close()


def metric_range(folder_or_file, metric):
    """``(smallest, largest)`` finite value of a metric column (``(None, None)`` where none is)."""
    con = _connect(folder_or_file)
    big = "9e999"   # SQLite reads it as infinity
    try:
        return con.execute(f"SELECT MIN({_q(metric)}), MAX({_q(metric)}) FROM samples WHERE {_q(metric)} "
                           f"BETWEEN -{big} AND {big} AND {_q(metric)} NOT IN (-{big}, {big})").fetchone()
    finally:
        con.close()


def stored_rows(folder, spec):
    """How many of ``spec``'s rows ``folder``'s table already holds (0 without a table, or where
    it holds another sweep, which the runner then refuses)."""
    path = Path(folder) / TABLE_FILE
    if not path.is_file():
        return 0
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        row = con.execute("SELECT value FROM meta WHERE key = 'spec_hash'").fetchone()
        if row is None or row[0] != spec.spec_hash:
            return 0
        return con.execute("SELECT COUNT(*) FROM samples").fetchone()[0]
    except sqlite3.DatabaseError:
        return 0
    finally:
        con.close()


def read_meta(folder_or_file):
    con = _connect(folder_or_file)
    try:
        return dict(con.execute("SELECT key, value FROM meta").fetchall())
    finally:
        con.close()
