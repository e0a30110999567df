"""Group commit of concurrent enqueues: each job committed before its caller returns, keys kept."""

from __future__ import annotations

import sqlite3
import threading
from pathlib import Path
from typing import Any

from server.store import JobRow, Store

THREADS, PER_THREAD = 8, 25


def _run_threads(fn: Any, n: int = THREADS) -> None:
    start = threading.Barrier(n)
    errors: list[BaseException] = []

    def body(i: int) -> None:
        start.wait()
        try:
            fn(i)
        except BaseException as exc:  # re-raised in the test thread
            errors.append(exc)

    threads = [threading.Thread(target=body, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]


def test_concurrent_enqueues_are_each_durable_before_returning(tmp_path: Path) -> None:
    store = Store(tmp_path)
    got: list[JobRow] = []
    lock = threading.Lock()

    def submit(i: int) -> None:
        for k in range(PER_THREAD):
            row, created = store.submit_job("home", {"thread": i, "k": k}, "fail")
            assert created and isinstance(row, JobRow)
            # Committed before returning: a separate connection (another process's view)
            # already sees the job and its audit record.
            other = sqlite3.connect(store.path)
            try:
                assert other.execute("SELECT state FROM jobs WHERE id=?", (row.id,)).fetchone()
                assert other.execute(
                    "SELECT 1 FROM audit WHERE target=?", (f"job:{row.id}",)
                ).fetchone()
            finally:
                other.close()
            with lock:
                got.append(row)

    _run_threads(submit)
    n = THREADS * PER_THREAD
    assert len({r.id for r in got}) == n
    assert len({r.queue_seq for r in got}) == n  # FIFO positions never shared
    for r in got:  # what each caller got back is what the database holds
        stored = store.get_job(r.id)
        assert stored is not None and stored.params == r.params and stored.state == "queued"
    first = store.next_queued()
    assert first is not None and first.queue_seq == min(r.queue_seq for r in got)
    store.close()


def test_a_key_used_concurrently_makes_one_job(tmp_path: Path) -> None:
    store = Store(tmp_path)
    results: list[tuple[JobRow | str, bool]] = []
    lock = threading.Lock()

    def submit(i: int) -> None:
        body_hash = "same" if i % 2 == 0 else "other"
        r = store.submit_job("home", {"i": i}, "fail", ("key-1", body_hash))
        with lock:
            results.append(r)

    _run_threads(submit)
    created = [r for r, c in results if c]
    assert len(created) == 1
    winner = created[0]
    assert isinstance(winner, JobRow)
    for found, was_created in results:
        if was_created:
            continue
        if isinstance(found, JobRow):  # the same body: the original job
            assert found.id == winner.id
        else:  # another body: the stored hash, for a 422
            assert found in ("same", "other")
    assert len(store.list_jobs()) == 1
    store.close()


def test_a_failing_insert_fails_alone(tmp_path: Path) -> None:
    store = Store(tmp_path)
    ok: list[int] = []
    failed: list[BaseException] = []

    def submit(i: int) -> None:
        # NULL violates jobs.task's NOT NULL inside the batch's transaction: this caller's
        # error, rolled back to its savepoint; the rest of its batch commits.
        task: Any = None if i == 3 else "home"
        try:
            row, _ = store.submit_job(task, {"i": i}, "fail")
            assert isinstance(row, JobRow)
            ok.append(row.id)
        except sqlite3.IntegrityError as exc:
            failed.append(exc)

    _run_threads(submit)
    assert len(failed) == 1 and len(ok) == THREADS - 1
    assert len(store.list_jobs()) == THREADS - 1
    store.close()
