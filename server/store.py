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


class Store:
    """One connection shared by the API threads and the runtime loop, serialised by a lock."""

    def __init__(self, data_dir: Path) -> None:
        data_dir.mkdir(parents=True, exist_ok=True)
        self.path = data_dir / "bartop.sqlite3"
        self._conn = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
        self._conn.row_factory = sqlite3.Row
        self._lock = threading.RLock()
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

    def create_job(
        self,
        task: str,
        params: dict[str, Any],
        on_failure: str,
        idempotency: tuple[str, str] | None = None,
        role: str = "operator",
    ) -> JobRow:
        """Insert a queued job, its idempotency key and its audit record in one durable
        transaction: one fsync per enqueue, not two."""
        now = time.time()
        with self._lock:
            self._conn.execute("BEGIN IMMEDIATE")
            try:
                cur = self._conn.execute(
                    "INSERT INTO jobs(task, params, on_failure, state, attempt, queue_seq, "
                    "created_at, updated_at) VALUES(?, ?, ?, 'queued', 1, ?, ?, ?)",
                    (task, json.dumps(params), on_failure, self._next_seq(), now, now),
                )
                job_id = int(cur.lastrowid or 0)
                if idempotency is not None:
                    self._conn.execute(
                        "INSERT INTO idempotency(key, body_hash, job_id, created_at) "
                        "VALUES(?, ?, ?, ?)",
                        (idempotency[0], idempotency[1], job_id, time.time()),
                    )
                self._conn.execute(
                    "INSERT INTO audit(t, role, action, target, detail) VALUES(?, ?, ?, ?, ?)",
                    (
                        time.time(),
                        role,
                        "submit",
                        f"job:{job_id}",
                        json.dumps({"task": task, "params": params}),
                    ),
                )
                self._conn.execute("COMMIT")
            except BaseException:
                self._conn.execute("ROLLBACK")
                raise
            return self.get_job(job_id)  # type: ignore[return-value]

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
