"""SQLite storage (WAL, synchronous=FULL): jobs, the append-only audit log, idempotency keys,
API tokens (hashed) and the runtime's durable flags (e-stop latch, clean-shutdown marker)."""

from __future__ import annotations

import hashlib
import json
import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

SCHEMA = """
CREATE TABLE IF NOT EXISTS jobs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    task TEXT NOT NULL,
    params TEXT NOT NULL,
    on_failure TEXT NOT NULL,
    state TEXT NOT NULL,
    attempt INTEGER NOT NULL DEFAULT 1,
    queue_seq INTEGER NOT NULL,
    created_at REAL NOT NULL,
    updated_at REAL NOT NULL,
    started_at REAL,
    finished_at REAL,
    result TEXT,
    error TEXT,
    timings TEXT,
    tree TEXT
);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, queue_seq);
CREATE TABLE IF NOT EXISTS audit (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    t REAL NOT NULL,
    role TEXT NOT NULL,
    action TEXT NOT NULL,
    target TEXT,
    detail TEXT
);
CREATE TABLE IF NOT EXISTS idempotency (
    key TEXT PRIMARY KEY,
    body_hash TEXT NOT NULL,
    job_id INTEGER NOT NULL,
    created_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS tokens (
    hash TEXT PRIMARY KEY,
    role TEXT NOT NULL,
    created_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS flags (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
-- The audit log is append-only: the database itself refuses edits and deletions.
CREATE TRIGGER IF NOT EXISTS audit_no_update BEFORE UPDATE ON audit
BEGIN SELECT RAISE(ABORT, 'audit log is append-only'); END;
CREATE TRIGGER IF NOT EXISTS audit_no_delete BEFORE DELETE ON audit
BEGIN SELECT RAISE(ABORT, 'audit log is append-only'); END;
"""

JSON_COLUMNS = ("params", "result", "timings", "tree")


def hash_token(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


@dataclass
class JobRow:
    id: int
    task: str
    params: dict[str, Any]
    on_failure: str
    state: str
    attempt: int
    queue_seq: int
    created_at: float
    updated_at: float
    started_at: float | None
    finished_at: float | None
    result: dict[str, Any] | None
    error: str | None
    timings: dict[str, Any] | None
    tree: dict[str, Any] | None


@dataclass
class _Insert:
    """One caller's job insert, waiting for a group commit."""

    task: str
    params_json: str
    params: dict[str, Any]
    on_failure: str
    idempotency: tuple[str, str] | None
    role: str
    result: tuple[JobRow | str, bool] | None = None
    error: BaseException | None = None


class Store:
    """One connection shared by the API threads and the runtime loop, serialised by a lock."""

    def __init__(self, data_dir: Path) -> None:
        data_dir.mkdir(parents=True, exist_ok=True)
        self.path = data_dir / "bartop.sqlite3"
        self._conn = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
        self._conn.row_factory = sqlite3.Row
        self._lock = threading.RLock()
        self._queue_lock = threading.Lock()
        self._queued: list[_Insert] = []  # job inserts waiting for the next group commit
        with self._lock:
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=FULL")
            self._conn.execute("PRAGMA foreign_keys=ON")
            self._conn.executescript(SCHEMA)

    def close(self) -> None:
        with self._lock:
            self._conn.close()

    # -- flags ------------------------------------------------------------------------------
    def get_flag(self, key: str, default: str | None = None) -> str | None:
        with self._lock:
            row = self._conn.execute("SELECT value FROM flags WHERE key=?", (key,)).fetchone()
        return default if row is None else str(row["value"])

    def set_flag(self, key: str, value: str) -> None:
        with self._lock:
            self._conn.execute(
                "INSERT INTO flags(key, value) VALUES(?, ?) "
                "ON CONFLICT(key) DO UPDATE SET value=excluded.value",
                (key, value),
            )

    # -- tokens -----------------------------------------------------------------------------
    def add_token(self, token: str, role: str) -> None:
        with self._lock:
            self._conn.execute(
                "INSERT INTO tokens(hash, role, created_at) VALUES(?, ?, ?)",
                (hash_token(token), role, time.time()),
            )

    def token_role(self, token: str) -> str | None:
        with self._lock:
            row = self._conn.execute(
                "SELECT role FROM tokens WHERE hash=?", (hash_token(token),)
            ).fetchone()
        return None if row is None else str(row["role"])

    # -- audit ------------------------------------------------------------------------------
    def audit(
        self,
        role: str,
        action: str,
        target: str | None = None,
        detail: dict[str, Any] | None = None,
    ) -> None:
        with self._lock:
            self._conn.execute(
                "INSERT INTO audit(t, role, action, target, detail) VALUES(?, ?, ?, ?, ?)",
                (time.time(), role, action, target, json.dumps(detail or {})),
            )

    def audit_log(self, limit: int = 100) -> list[dict[str, Any]]:
        with self._lock:
            rows = self._conn.execute(
                "SELECT * FROM audit ORDER BY id DESC LIMIT ?", (limit,)
            ).fetchall()
        return [dict(r) | {"detail": json.loads(r["detail"] or "{}")} for r in rows]

    # -- jobs -------------------------------------------------------------------------------
    def _row(self, r: sqlite3.Row) -> JobRow:
        d = dict(r)
        for c in JSON_COLUMNS:
            d[c] = None if d[c] is None else json.loads(d[c])
        return JobRow(**d)

    def _next_seq(self) -> int:
        row = self._conn.execute("SELECT COALESCE(MAX(queue_seq), 0) + 1 AS s FROM jobs").fetchone()
        return int(row["s"])

    def submit_job(
        self,
        task: str,
        params: dict[str, Any],
        on_failure: str,
        idempotency: tuple[str, str] | None = None,
        role: str = "operator",
    ) -> tuple[JobRow | str, bool]:
        """Durably enqueue; returns (job, True) once committed, or, when the idempotency key
        is already taken, (the original job, False) if the body hash matches, else (the stored
        hash, False).

        Group commit: concurrent callers queue their insert, and whichever takes the write
        lock first commits everything queued so far in one transaction, one fsync, then every
        caller returns with its own result. Each result is still committed before it returns.
        """
        req = _Insert(task, json.dumps(params), params, on_failure, idempotency, role)
        with self._queue_lock:
            self._queued.append(req)
        with self._lock:
            if req.result is None and req.error is None:
                with self._queue_lock:
                    batch, self._queued = self._queued, []
                self._commit(batch)
        if req.error is not None:
            raise req.error
        assert req.result is not None
        return req.result

    def _commit(self, batch: list[_Insert]) -> None:
        """One transaction for a batch of inserts (held: self._lock). A request that fails
        (a key taken within the batch is not a failure) fails alone, through a savepoint."""
        conn = self._conn
        conn.execute("BEGIN IMMEDIATE")
        try:
            seq = self._next_seq()
            done: list[tuple[_Insert, tuple[JobRow | str, bool]]] = []
            for req in batch:
                conn.execute("SAVEPOINT one")
                try:
                    done.append((req, self._insert(req, seq)))
                    conn.execute("RELEASE one")
                except Exception as exc:
                    conn.execute("ROLLBACK TO one")
                    conn.execute("RELEASE one")
                    req.error = exc
                    continue
                if done[-1][1][1]:
                    seq += 1
            conn.execute("COMMIT")
        except BaseException as exc:
            conn.execute("ROLLBACK")
            for req in batch:
                req.error = req.error or exc
            raise
        for req, result in done:
            req.result = result

    def _insert(self, req: _Insert, seq: int) -> tuple[JobRow | str, bool]:
        conn = self._conn
        if req.idempotency is not None:
            known = conn.execute(
                "SELECT body_hash, job_id FROM idempotency WHERE key=?", (req.idempotency[0],)
            ).fetchone()
            if known is not None:
                if known["body_hash"] != req.idempotency[1]:
                    return str(known["body_hash"]), False
                original = conn.execute("SELECT * FROM jobs WHERE id=?", (known["job_id"],))
                return self._row(original.fetchone()), False
        now = time.time()
        cur = conn.execute(
            "INSERT INTO jobs(task, params, on_failure, state, attempt, queue_seq, "
            "created_at, updated_at) VALUES(?, ?, ?, 'queued', 1, ?, ?, ?)",
            (req.task, req.params_json, req.on_failure, seq, now, now),
        )
        job_id = int(cur.lastrowid or 0)
        if req.idempotency is not None:
            conn.execute(
                "INSERT INTO idempotency(key, body_hash, job_id, created_at) VALUES(?, ?, ?, ?)",
                (req.idempotency[0], req.idempotency[1], job_id, now),
            )
        conn.execute(
            "INSERT INTO audit(t, role, action, target, detail) VALUES(?, ?, ?, ?, ?)",
            (
                now,
                req.role,
                "submit",
                f"job:{job_id}",
                json.dumps({"task": req.task, "params": req.params}),
            ),
        )
        # The row as inserted, without reading it back.
        row = JobRow(
            id=job_id,
            task=req.task,
            params=json.loads(req.params_json),
            on_failure=req.on_failure,
            state="queued",
            attempt=1,
            queue_seq=seq,
            created_at=now,
            updated_at=now,
            started_at=None,
            finished_at=None,
            result=None,
            error=None,
            timings=None,
            tree=None,
        )
        return row, True

    def idempotent_job(self, key: str) -> tuple[str, int] | None:
        with self._lock:
            row = self._conn.execute(
                "SELECT body_hash, job_id FROM idempotency WHERE key=?", (key,)
            ).fetchone()
        return None if row is None else (str(row["body_hash"]), int(row["job_id"]))

    def get_job(self, job_id: int) -> JobRow | None:
        with self._lock:
            r = self._conn.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
        return None if r is None else self._row(r)

    def list_jobs(self, state: str | None = None, limit: int = 100) -> list[JobRow]:
        with self._lock:
            if state is None:
                rows = self._conn.execute(
                    "SELECT * FROM jobs ORDER BY id DESC LIMIT ?", (limit,)
                ).fetchall()
            else:
                rows = self._conn.execute(
                    "SELECT * FROM jobs WHERE state=? ORDER BY id DESC LIMIT ?", (state, limit)
                ).fetchall()
        return [self._row(r) for r in rows]

    def next_queued(self) -> JobRow | None:
        with self._lock:
            r = self._conn.execute(
                "SELECT * FROM jobs WHERE state='queued' ORDER BY queue_seq LIMIT 1"
            ).fetchone()
        return None if r is None else self._row(r)

    def update_job(self, job_id: int, **fields: Any) -> JobRow:
        """Update columns of a job; JSON columns are serialised here."""
        if not fields:
            raise ValueError("nothing to update")
        # updated_at orders the job's versions for clients that see it from two paths
        # (a response and an event) in either order.
        fields.setdefault("updated_at", time.time())
        cols, vals = [], []
        for k, v in fields.items():
            cols.append(f"{k}=?")
            vals.append(json.dumps(v) if k in JSON_COLUMNS and v is not None else v)
        with self._lock:
            self._conn.execute(f"UPDATE jobs SET {', '.join(cols)} WHERE id=?", (*vals, job_id))
            return self.get_job(job_id)  # type: ignore[return-value]

    def update_job_if(self, job_id: int, while_state: str, **fields: Any) -> JobRow | None:
        """Update a job only if it is still in `while_state` (one statement, so it can't race a
        transition made under the job manager's lock); None when it was not."""
        fields.setdefault("updated_at", time.time())
        cols = [f"{k}=?" for k in fields]
        vals = [
            json.dumps(v) if k in JSON_COLUMNS and v is not None else v for k, v in fields.items()
        ]
        with self._lock:
            cur = self._conn.execute(
                f"UPDATE jobs SET {', '.join(cols)} WHERE id=? AND state=?",
                (*vals, job_id, while_state),
            )
            return self.get_job(job_id) if cur.rowcount else None

    def requeue(self, job_id: int) -> JobRow:
        """Put a finished job at the back of the queue as its next attempt."""
        with self._lock:
            self._conn.execute(
                "UPDATE jobs SET state='queued', attempt=attempt+1, queue_seq=?, updated_at=?, "
                "started_at=NULL, finished_at=NULL, result=NULL, error=NULL, timings=NULL, "
                "tree=NULL WHERE id=?",
                (self._next_seq(), time.time(), job_id),
            )
            return self.get_job(job_id)  # type: ignore[return-value]

    def interrupt_running(self) -> list[int]:
        """Start-up recovery: jobs a dead process left running or paused become interrupted."""
        with self._lock:
            rows = self._conn.execute(
                "SELECT id FROM jobs WHERE state IN ('running', 'paused')"
            ).fetchall()
            ids = [int(r["id"]) for r in rows]
            self._conn.execute(
                "UPDATE jobs SET state='interrupted', finished_at=?, updated_at=?, "
                "error=COALESCE(error, 'the server stopped while this job ran') "
                "WHERE state IN ('running', 'paused')",
                (time.time(), time.time()),
            )
        return ids
