"""The results store: one SQLite file per sweep (queryable with sqlite3).

Tables: ``experiment`` (key/value: name, point-set hash), ``points``
(point_id, idx, params as JSON) and ``results`` (point_id primary key, so a
point is never recorded twice; status, error, metric columns, the full
metrics as JSON).  The view ``runs`` joins them with one column per varied
parameter.  Results are committed in groups (WAL, synchronous=FULL: one
fsync a group), and a point counts as done only once its group has
committed, so an interrupted sweep loses nothing it reported done and a
rerun computes the rest.
"""
from __future__ import annotations

import hashlib
import json
import sqlite3
import time
from pathlib import Path

from ...analysis.metrics import METRICS as REGISTRY
from ...analysis.metrics import WALL
from ...core.errors import HexcpgError
from ..versions import software_versions
from .spec import Experiment

#: Scalar metric columns of ``results``, in order: the metric registry, then the wall time.
METRIC_COLUMNS = [(m.name, m.column) for m in (*REGISTRY, WALL)]
METRICS = [c for c, _ in METRIC_COLUMNS]


class ResultStore:
    FILE = "results.sqlite"

    def __init__(self, folder: Path, readonly: bool = False):
        self.folder = Path(folder)
        self.path = self.folder / self.FILE
        try:
            if readonly:  # reading a store never changes it
                self.db = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True, timeout=60)
                self.db.execute("SELECT COUNT(*) FROM results").fetchone()
                self.columns = {r[1] for r in self.db.execute("PRAGMA table_info(results)")}
                return
            self.folder.mkdir(parents=True, exist_ok=True)
            self._open()
        except sqlite3.DatabaseError as e:
            raise HexcpgError(f"{self.path} is not a readable hexcpg results store: {e}") from None

    def _open(self) -> None:
        self.db = sqlite3.connect(self.path, timeout=60)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        cols = ", ".join(f"{c} {t}" for c, t in METRIC_COLUMNS)
        with self.db:
            self.db.execute("CREATE TABLE IF NOT EXISTS experiment (key TEXT PRIMARY KEY, value TEXT)")
            self.db.execute("CREATE TABLE IF NOT EXISTS points (point_id TEXT PRIMARY KEY, idx INTEGER, params TEXT)")
            self.db.execute(f"CREATE TABLE IF NOT EXISTS results (point_id TEXT PRIMARY KEY REFERENCES points, "
                            f"status TEXT, error TEXT, {cols}, metrics TEXT, finished_at REAL)")
            # a store made by an older hexcpg gains the metric columns added since (empty)
            have = {r[1] for r in self.db.execute("PRAGMA table_info(results)")}
            for c, t in METRIC_COLUMNS:
                if c not in have:
                    self.db.execute(f"ALTER TABLE results ADD COLUMN {c} {t}")
        self.columns = {c for c, _t in METRIC_COLUMNS}

    # -- the experiment ------------------------------------------------------
    def meta(self) -> dict:
        return dict(self.db.execute("SELECT key, value FROM experiment"))

    def attach(self, exp: Experiment) -> None:
        """Bind the store to an experiment, or refuse one whose points changed."""
        ids = exp.point_ids
        digest = hashlib.sha256("\n".join(sorted(ids)).encode()).hexdigest()[:16]
        m = self.meta()
        if m.get("points_hash") and m["points_hash"] != digest:
            old = {r[0] for r in self.db.execute("SELECT point_id FROM points")}
            new = set(ids)
            raise HexcpgError(
                f"the experiment changed since {self.path} was made ({len(new - old)} new points, "
                f"{len(old - new)} removed); use a new --out folder or delete it")
        made_with = m.get("versions")
        now = json.dumps(software_versions(), sort_keys=True)
        if made_with and self.count():
            old, new = json.loads(made_with), json.loads(now)
            changed = [k for k in ("hexcpg", "mujoco", "numpy") if old.get(k) != new.get(k)]
            if changed:
                raise HexcpgError(
                    f"{self.path} holds results made with " + ", ".join(f"{k} {old.get(k)}" for k in changed)
                    + "; this is " + ", ".join(f"{k} {new.get(k)}" for k in changed)
                    + ": the new points could differ from the old ones, so they are not mixed; use a new --out "
                      "folder (or delete this one)")
        with self.db:
            for k, v in (("name", exp.name), ("description", exp.description), ("points_hash", digest),
                         ("versions", now),
                         ("n_points", str(len(ids))), ("varied", json.dumps(list(exp.varied)))):
                self.db.execute("INSERT OR REPLACE INTO experiment VALUES (?, ?)", (k, v))
            self.db.executemany("INSERT OR IGNORE INTO points VALUES (?, ?, ?)",
                                [(pid, i, json.dumps(p, sort_keys=True)) for i, (pid, p) in enumerate(zip(ids, exp.points))])
            self._make_view(exp.varied)

    def _make_view(self, varied) -> None:
        cols = "".join(f", json_extract(p.params, '$.{v}') AS \"{v}\"" for v in varied)
        self.db.execute("DROP VIEW IF EXISTS runs")
        self.db.execute(f"CREATE VIEW runs AS SELECT p.idx, p.point_id{cols}, r.* FROM points p "
                        f"JOIN results r USING (point_id) ORDER BY p.idx")

    # -- results -----------------------------------------------------------
    def done_ids(self) -> set[str]:
        return {r[0] for r in self.db.execute("SELECT point_id FROM results")}

    def record(self, pid: str, result: dict) -> bool:
        """Commit one point's result; False if it was already recorded."""
        return self.record_many([(pid, result)]) == 1

    def record_many(self, results: list[tuple[str, dict]]) -> int:
        """Commit several points' results in one transaction; how many were new."""
        names = ["point_id", "status", "error", *METRICS, "metrics", "finished_at"]
        sql = f"INSERT OR IGNORE INTO results ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})"
        new = 0
        now = time.time()
        with self.db:
            for pid, result in results:
                m = result.get("metrics", {})
                cur = self.db.execute(sql, [pid, result["status"], result.get("error"), *[m.get(c) for c in METRICS],
                                            json.dumps(m, sort_keys=True), now])
                new += cur.rowcount == 1
        return new

    def rows(self) -> tuple[list[str], list[dict]]:
        """(parameter names, one dict per recorded point: parameters then metrics), in point order."""
        varied = json.loads(self.meta().get("varied", "[]"))
        out = []
        cols = ", ".join(f"r.{c}" if c in self.columns else f"NULL AS {c}" for c in METRICS)
        q = (f"SELECT p.idx, p.params, r.status, r.error, {cols} FROM points p "
             f"JOIN results r USING (point_id) ORDER BY p.idx")
        for row in self.db.execute(q):
            params = json.loads(row[1])
            rec = {k: params.get(k) for k in varied}
            rec.update(status=row[2], error=row[3])
            rec.update(dict(zip(METRICS, row[4:])))
            out.append(rec)
        return varied, out

    def to_dataframe(self):
        """One row per recorded point (its parameters, status and metrics) as a
        pandas DataFrame (pip install 'hexcpg[notebook]' for pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install 'hexcpg[notebook]'") from None
        varied, rows = self.rows()
        return pd.DataFrame(rows, columns=[*varied, "status", "error", *METRICS])

    def full_metrics(self) -> list[tuple[dict, dict]]:
        """(parameters, every metric incl. series) per recorded point, in point order."""
        q = "SELECT p.params, r.metrics FROM points p JOIN results r USING (point_id) ORDER BY p.idx"
        return [(json.loads(a), json.loads(b or "{}")) for a, b in self.db.execute(q)]

    def count(self) -> int:
        return self.db.execute("SELECT COUNT(*) FROM results").fetchone()[0]

    def close(self) -> None:
        self.db.close()


def open_existing(folder: Path) -> ResultStore:
    if not (Path(folder) / ResultStore.FILE).exists():
        raise HexcpgError(f"{folder} has no {ResultStore.FILE} (run hexcpg sweep ... --out {folder} first)")
    return ResultStore(folder, readonly=True)
