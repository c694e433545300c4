"""The results store: one SQLite file per sweep (queryable with sqlite3).

Tables: ``experiment`` (key/value: name, point-set hash), ``points``
(point_id, idx, params as JSON) and ``results`` (point_id primary key, so a
point is never recorded twice; status, error, metric columns, the full
metrics as JSON, and ``row_sha256``, a checksum of all of these).  The view
``runs`` joins them with one column per varied parameter.  Results are
committed in groups (WAL, synchronous=FULL: one fsync a group), and a point
counts as done only once its group has committed and the store is still
the file the sweep opened, so an interrupted sweep loses nothing it
reported done and a rerun computes the rest.  A finished store is switched
back to a single file (journal_mode=DELETE), so it opens from read-only
media.  On read every row is checked against its checksum (and its
parameters against their point id); a damaged row is reported by id and
left out.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import re
import sqlite3
import time
from pathlib import Path

from ...analysis.metrics import METRICS as REGISTRY
from ...analysis.metrics import WALL
from ...core.errors import HexcpgError
from ...core.folders import check_inside
from ..versions import software_versions
from .spec import Experiment, point_id

log = logging.getLogger("hexcpg")

def metric_columns() -> list[tuple[str, str]]:
    """Scalar metric columns of ``results``, in order: the metric registry as
    it is now (a registered metric included), then the wall time."""
    return [(m.name, m.column) for m in (*REGISTRY, WALL)]


def metric_names() -> list[str]:
    return [c for c, _ in metric_columns()]
#: How long a write waits for a store another process holds [s].
LOCK_WAIT_S = 30.0
_POINT_ID = re.compile(r"^[0-9a-f]{16}$")


def _canonical(v):
    """A value as SQLite gives it back (booleans as integers, NaN as NULL)."""
    if v is None or isinstance(v, str):
        return v
    if hasattr(v, "item") and type(v).__module__ == "numpy":
        v = v.item()
    if isinstance(v, (bool, int, float)):  # a REAL column keeps 3 as 3.0, an INTEGER one 3.0 as 3
        v = float(v)
        return None if math.isnan(v) else v
    return v


def row_checksum(values: list) -> str:
    """SHA-256 of a results row's point id, status, error and metrics JSON
    (the value columns are checked against that JSON on read)."""
    blob = json.dumps([_canonical(v) for v in values], separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def holders(path: Path) -> str:
    """Which other processes have ``path`` open (Linux /proc), for a message."""
    target, found = os.path.realpath(path), []
    for pid in filter(str.isdigit, os.listdir("/proc") if os.path.isdir("/proc") else []):
        if int(pid) == os.getpid():
            continue
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
            if any(os.path.realpath(f"/proc/{pid}/fd/{fd}") == target for fd in fds):
                cmd = open(f"/proc/{pid}/cmdline", "rb").read().decode(errors="replace")
                found.append(f"pid {pid} ({' '.join(cmd.replace(chr(0), ' ').split())[:60]})")
        except OSError:
            continue
    return ", ".join(found) if found else "another process"


def _is_locked(e: sqlite3.Error) -> bool:
    return isinstance(e, sqlite3.OperationalError) and ("locked" in str(e) or "busy" in str(e))


class ResultStore:
    FILE = "results.sqlite"

    def __init__(self, folder: Path, readonly: bool = False):
        self.folder = Path(folder)
        self.path = check_inside(self.folder, self.folder / self.FILE)
        self.damaged: list[tuple[str, str]] = []  # (point id, why) of rows left out by the last read
        self._reported: set[str] = set()
        self.identity = None
        try:
            if readonly:  # reading a store never changes it
                self._open_readonly()
            else:
                self.folder.mkdir(parents=True, exist_ok=True)
                self._open()
        except sqlite3.Error as e:
            raise self.fault(e) from None
        except OSError as e:
            raise HexcpgError(f"cannot open {self.path}: {e.strerror or e}") from None

    # -- opening -------------------------------------------------------------
    def fault(self, e: sqlite3.Error) -> HexcpgError:
        """A SQLite error as one line naming the store and the cause."""
        text = str(e)
        if _is_locked(e):
            return HexcpgError(f"{self.path} is locked by {holders(self.path)} (waited {LOCK_WAIT_S:g} s); let it "
                               "finish, or use another --out")
        if "disk is full" in text or "disk I/O" in text:
            return HexcpgError(f"cannot write {self.path}: {text} (a full disk or the file size limit); what was "
                               "recorded before stays recorded: free space and rerun to resume")
        if "readonly" in text or "read-only" in text:
            return HexcpgError(f"cannot write {self.path}: it is on read-only storage or not writable ({text})")
        if "not a database" in text or "malformed" in text or "no such table" in text:
            return HexcpgError(f"{self.path} is not a readable hexcpg results store: {text}")
        return HexcpgError(f"{self.path}: {text}")

    def _check_schema(self) -> None:
        tables = {r[0] for r in self.db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if tables and not {"experiment", "points", "results"} <= tables:
            raise HexcpgError(f"{self.path} is a SQLite file but not a hexcpg results store (its tables: "
                              f"{', '.join(sorted(tables))}); use another --out")

    def _open_readonly(self) -> None:
        uri = self.path.resolve().as_uri()
        self.db = sqlite3.connect(f"{uri}?mode=ro", uri=True, timeout=LOCK_WAIT_S)
        try:
            self.db.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
        except sqlite3.OperationalError:
            # read-only media and a store left in WAL mode (killed before it finished): its -shm file
            # cannot be made, so read the file as it is (rows only in its -wal file are not seen)
            self.db.close()
            if os.access(self.folder, os.W_OK):
                raise
            self.db = sqlite3.connect(f"{uri}?immutable=1", uri=True)
            log.warning("%s is on read-only storage and was not closed cleanly: reading it as it is", self.path)
        self._check_schema()
        self.db.execute("SELECT COUNT(*) FROM results").fetchone()
        self.columns = {r[1] for r in self.db.execute("PRAGMA table_info(results)")}

    def _open(self) -> None:
        self.db = sqlite3.connect(self.path, timeout=0.5)
        self._write(self._check_schema)
        self._write(lambda: None, "PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")
        cols = ", ".join(f"{c} {t}" for c, t in metric_columns())

        def schema():
            self.db.execute("CREATE TABLE IF NOT EXISTS experiment (key TEXT PRIMARY KEY, value TEXT)")
            self.db.execute("CREATE TABLE IF NOT EXISTS points (point_id TEXT PRIMARY KEY, idx INTEGER, params TEXT)")
            self.db.execute(f"CREATE TABLE IF NOT EXISTS results (point_id TEXT PRIMARY KEY REFERENCES points, "
                            f"status TEXT, error TEXT, {cols}, metrics TEXT, finished_at REAL, row_sha256 TEXT)")
            # a store made by an older hexcpg gains the columns added since (empty)
            have = {r[1] for r in self.db.execute("PRAGMA table_info(results)")}
            for c, t in [*metric_columns(), ("row_sha256", "TEXT")]:
                if c not in have:
                    self.db.execute(f"ALTER TABLE results ADD COLUMN {c} {t}")
        self._write(schema)
        self.columns = {c for c, _t in metric_columns()} | {"row_sha256"}
        st = os.stat(self.path)
        self.identity = (st.st_dev, st.st_ino)

    def _write(self, fn, pragma: str | None = None):
        """Run ``fn`` in one transaction (or ``pragma``); a store another
        process holds is waited for, at most LOCK_WAIT_S, saying so once."""
        deadline, warned = time.monotonic() + LOCK_WAIT_S, False
        while True:
            try:
                if pragma:
                    return self.db.execute(pragma).fetchall()
                with self.db:
                    return fn()
            except sqlite3.Error as e:
                if not _is_locked(e) or time.monotonic() > deadline:
                    raise self.fault(e) from None
                if not warned:
                    log.warning("%s is locked by %s; waiting up to %g s", self.path, holders(self.path), LOCK_WAIT_S)
                    warned = True
                time.sleep(0.2)

    def check_present(self) -> None:
        """Refuse to go on if the store file was removed or replaced since it was opened."""
        try:
            st = os.stat(self.path)
            same = (st.st_dev, st.st_ino) == self.identity
        except FileNotFoundError:
            same = False
        if not same:
            raise HexcpgError(f"{self.path} was removed or replaced while the sweep ran: the points computed since "
                              "are not on disk; nothing more is recorded (rerun the sweep to compute them again)")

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

        def write():
            for k, v in (("name", exp.name), ("description", exp.description), ("points_hash", digest),
                         ("versions", now), ("row_checksums", "sha256"),
                         ("n_points", str(len(ids))), ("varied", json.dumps(list(exp.varied)))):
                self.db.execute("INSERT OR REPLACE INTO experiment VALUES (?, ?)", (k, v))
            rows = ((pid, i, json.dumps(p, sort_keys=True)) for i, (pid, p) in enumerate(zip(ids, exp.points)))
            self.db.executemany("INSERT OR IGNORE INTO points VALUES (?, ?, ?)", rows)  # made lazily, per try
            self._make_view(exp.varied)
        self._write(write)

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
        """Commit several points' results in one transaction; how many were
        new.  The store must still be the file that was opened, before and
        after the commit (else the rows would not be on disk)."""
        metrics = metric_names()
        names = ["point_id", "status", "error", *metrics, "metrics", "finished_at", "row_sha256"]
        sql = f"INSERT OR IGNORE INTO results ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})"
        now = time.time()
        rows = []
        for pid, result in results:
            m = result.get("metrics", {})
            blob = json.dumps(m, sort_keys=True)
            rows.append([pid, result["status"], result.get("error"), *[m.get(c) for c in metrics], blob, now,
                         row_checksum([pid, result["status"], result.get("error"), blob])])

        def write():
            return sum(self.db.execute(sql, [_canonical(v) for v in row]).rowcount == 1 for row in rows)
        self.check_present()
        new = self._write(write)
        self.check_present()
        return new

    def _checked(self, pid, params_json, values, names) -> tuple[dict, dict] | None:
        """(params, metrics) of a row that matches its checksum (over its id,
        status, error and metrics JSON) and whose value columns equal the
        metrics JSON, else None (recorded in self.damaged)."""
        rid, status, error, *cols, blob, stored = values
        why = None
        if stored is None:
            why = "no checksum" if self._checksummed else None
        elif row_checksum([rid, status, error, blob]) != stored:
            why = "its checksum does not match"
        try:
            params = json.loads(params_json)
            metrics = json.loads(blob or "{}")
        except (TypeError, ValueError):
            params, metrics, why = None, None, why or "its JSON is damaged"
        if why is None and stored is not None:
            bad = [n for n, v in zip(names, cols) if n in self.columns and _canonical(v) != _canonical(metrics.get(n))]
            if bad:
                why = f"its {bad[0]} column differs from its recorded metrics"
        if why is None and (not _POINT_ID.match(str(pid)) or point_id(params) != pid):
            why = "its parameters do not match its point id"
        if why:
            self.damaged.append((str(pid), why))
            return None
        return params, metrics

    def _read(self):
        """(point id, params, status, error, metric columns, metrics) of every intact row, in point order."""
        self.damaged = []
        self._checksummed = bool(self.meta().get("row_checksums"))  # older stores have none to check
        names = metric_names()
        cols = ", ".join(f"r.{c}" if c in self.columns else f"NULL AS {c}" for c in names)
        check = "r.row_sha256" if "row_sha256" in self.columns else "NULL"
        q = (f"SELECT p.point_id, p.params, r.point_id, r.status, r.error, {cols}, r.metrics, {check} FROM points p "
             f"JOIN results r USING (point_id) ORDER BY p.idx")
        try:
            for row in self.db.execute(q):
                pid, params_json, values = row[0], row[1], row[2:]
                ok = self._checked(pid, params_json, values, names)
                if ok is not None:
                    yield pid, ok[0], row[3], row[4], row[5:5 + len(names)], ok[1]
        except sqlite3.Error as e:
            raise self.fault(e) from None
        for pid, why in self.damaged:
            if pid not in self._reported:  # once per store, however often it is read
                self._reported.add(pid)
                log.warning("%s: the row of point %s is damaged (%s): left out", self.path, pid, why)

    def rows(self, with_ids: bool = False) -> tuple[list[str], list[dict]]:
        """(parameter names, one dict per intact recorded point: parameters
        then metrics; with ``point_id`` first when asked), in point order."""
        varied = json.loads(self.meta().get("varied", "[]"))
        out = []
        for pid, params, status, error, values, _m in self._read():
            rec = {"point_id": pid} if with_ids else {}
            rec.update({k: params.get(k) for k in varied})
            rec.update(status=status, error=error)
            rec.update(dict(zip(metric_names(), values)))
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
        return pd.DataFrame(rows, columns=[*varied, "status", "error", *metric_names()])

    def full_metrics(self, with_ids: bool = False) -> list[tuple]:
        """(parameters, every metric incl. series) per intact recorded point,
        in point order; (point id, parameters, metrics) with ``with_ids``."""
        return [(pid, p, m) if with_ids else (p, m) for pid, p, _s, _e, _v, m in self._read()]

    def count(self) -> int:
        return self.db.execute("SELECT COUNT(*) FROM results").fetchone()[0]

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self, finished: bool = False) -> None:
        """Close; a finished store becomes one file again (no -wal, -shm),
        unless another sweep still has it open."""
        if finished:
            try:
                self.db.execute("PRAGMA journal_mode=DELETE").fetchall()
            except sqlite3.Error:
                pass  # another writer holds it: it switches the mode when it finishes
        self.db.close()


def open_existing(folder: Path) -> ResultStore:
    if not (Path(folder) / ResultStore.FILE).exists():
        raise HexcpgError(f"{folder} has no {ResultStore.FILE} (run hexcpg sweep ... --out {folder} first)")
    return ResultStore(folder, readonly=True)
