"""The job queue and state machine: one robot runs one job at a time, FIFO.

States: queued → running ⇄ paused → succeeded | failed | cancelled | interrupted. API threads
call the command methods; the runtime loop thread calls `tick()` between physics steps. One
lock serialises both, so every transition is checked against the state it starts from.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from behaviors import BehaviorError, Executor, Status, Subscription, flatten_snapshot
from robot import World
from tasks import CATALOG, TaskCatalog, TaskContext, TaskError

from .store import JobRow, Store

TERMINAL = frozenset({"succeeded", "failed", "cancelled", "interrupted"})
RETRYABLE = frozenset({"failed", "cancelled", "interrupted"})
TREE_SAVE_PERIOD_S = 1.0  # wall seconds between progress snapshots of a running job


class JobError(Exception):
    """A refused job command, with the HTTP status it maps to."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


@dataclass
class ActiveJob:
    id: int
    executor: Executor
    ctx: TaskContext
    sub: Subscription
    sim_start_s: float
    wall_start_s: float
    last_saved_wall_s: float = 0.0
    #: node id -> its last status seen in the deltas: a breakpoint hits when it leaves idle.
    breakpoints: dict[int, str] = field(default_factory=dict)


def body_hash(task: str, params: dict[str, Any], on_failure: str) -> str:
    canon = json.dumps({"task": task, "params": params, "on_failure": on_failure}, sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()


class JobManager:
    def __init__(
        self,
        store: Store,
        world: World,
        publish: Callable[[str, float, Any], None],
        catalog: TaskCatalog = CATALOG,
        queue_paused: bool = False,
    ) -> None:
        self.store = store
        self.world = world
        self.catalog = catalog
        self._publish = publish
        self.lock = threading.RLock()
        self.active: ActiveJob | None = None
        self.queue_paused = queue_paused
        self.queue_paused_reason = "recovered from an unclean stop" if queue_paused else None
        # The watchdog's view of the loop thread: when the running tree's tick began (wall,
        # perf_counter), None between ticks. A plain attribute: read without the lock, which
        # a stuck tick holds.
        self.tick_started_s: float | None = None
        self._protective: str | None = None  # a watchdog stop the loop thread hasn't seen yet

    # -- queries ------------------------------------------------------------------------------
    def get(self, job_id: int) -> JobRow:
        row = self.store.get_job(job_id)
        if row is None:
            raise JobError(404, f"job {job_id} not found")
        return row

    def tree(self, job_id: int, flatten: bool = False) -> dict[str, Any]:
        """The job's snapshot; ``flatten`` folds one-operator chains into n-ary nodes."""
        with self.lock:
            row = self.get(job_id)
            if self.active is not None and self.active.id == job_id:
                snap = self.active.executor.snapshot(flatten)
                return {**snap, "breakpoints": sorted(self.active.breakpoints)}
            if row.tree is None:
                raise JobError(404, f"job {job_id} has no tree yet (state {row.state})")
            tree = dict(row.tree)
            if flatten and isinstance(tree.get("root"), dict):
                tree["root"] = flatten_snapshot(tree["root"])
            return {**tree, "breakpoints": []}

    def set_breakpoint(self, job_id: int, node_id: int, on: bool, role: str) -> list[int]:
        """Pause the job when node ``node_id`` starts (checked after each tick); returns the
        job's breakpoints."""
        with self.lock:
            self._require(job_id, {"running", "paused"}, "set a breakpoint on")
            assert self.active is not None
            try:
                node = self.active.executor.node(node_id)
            except (BehaviorError, KeyError, IndexError):
                raise JobError(404, f"job {job_id} has no node {node_id}") from None
            bps = self.active.breakpoints
            if on:
                bps[node_id] = node.status.value
            else:
                bps.pop(node_id, None)
            self.store.audit(role, "breakpoint", f"job:{job_id}/node:{node_id}", {"on": on})
            return sorted(bps)

    # -- commands from the API ----------------------------------------------------------------
    def submit(
        self,
        task: str,
        params: dict[str, Any],
        on_failure: str,
        role: str,
        idempotency_key: str | None = None,
    ) -> tuple[JobRow, bool]:
        """Validate and durably enqueue; returns (job, created). Raises JobError(422/...)."""
        try:
            spec = self.catalog.get(task)
            spec.parse(params)
            self.catalog.check_scene(task, self.world.scene_spec)
        except TaskError as exc:
            raise JobError(422, str(exc)) from None
        except ValidationError as exc:
            raise JobError(422, f"invalid params for task {task!r}: {_errors(exc)}") from None
        digest = body_hash(task, params, on_failure)
        # No job-manager lock: the store commits concurrent submits together (group commit)
        # and settles a reused Idempotency-Key inside that transaction.
        found, created = self.store.submit_job(
            task,
            params,
            on_failure,
            None if idempotency_key is None else (idempotency_key, digest),
            role,
        )
        if not created:
            if isinstance(found, str):
                raise JobError(422, "Idempotency-Key was already used with another body")
            return found, False
        assert isinstance(found, JobRow)
        row = found
        self._job_event(row)
        return row, True

    def pause(self, job_id: int, role: str) -> JobRow:
        with self.lock:
            row = self._require(job_id, {"running"}, "pause")
            assert self.active is not None
            self.active.executor.pause()
            row = self.store.update_job(job_id, state="paused")
            self.store.audit(role, "pause", f"job:{job_id}")
        return self._job_event(row)

    def resume(self, job_id: int, role: str) -> JobRow:
        with self.lock:
            row = self._require(job_id, {"paused"}, "resume")
            if self.world.estopped:
                raise JobError(409, "the e-stop is latched: release it before resuming")
            assert self.active is not None
            self.active.executor.resume()
            row = self.store.update_job(job_id, state="running")
            self.store.audit(role, "resume", f"job:{job_id}")
        return self._job_event(row)

    def cancel(self, job_id: int, role: str) -> JobRow:
        with self.lock:
            row = self._require(job_id, {"queued", "running", "paused"}, "cancel")
            if row.state == "queued":
                row = self.store.update_job(job_id, state="cancelled", finished_at=time.time())
            else:
                assert self.active is not None
                self.active.executor.halt()
                self.world.hold()
                row = self._finish("cancelled", "cancelled by the operator")
            self.store.audit(role, "cancel", f"job:{job_id}")
        return self._job_event(row)

    def retry(self, job_id: int, role: str) -> JobRow:
        """The next attempt of a finished job, queued at the back (motion is never re-run
        automatically: this is the explicit operator action)."""
        with self.lock:
            row = self.get(job_id)
            if row.state not in RETRYABLE:
                raise JobError(
                    409,
                    f"cannot retry job {job_id}: it is {row.state}; only "
                    f"{', '.join(sorted(RETRYABLE))} jobs can be retried",
                )
            row = self.store.requeue(job_id)
            self.store.audit(role, "retry", f"job:{job_id}", {"attempt": row.attempt})
        return self._job_event(row)

    def node_command(self, job_id: int, node_id: int, verb: str, role: str) -> JobRow:
        with self.lock:
            row = self._require(job_id, {"paused"}, f"{verb} a node of")
            assert self.active is not None
            ex = self.active.executor
            try:
                ex.node(node_id)
            except (BehaviorError, KeyError, IndexError):
                raise JobError(404, f"job {job_id} has no node {node_id}") from None
            if self.world.estopped:
                raise JobError(409, "the e-stop is latched: release it first")
            try:
                ex.retry(node_id) if verb == "retry" else ex.skip(node_id)
            except BehaviorError as exc:
                raise JobError(409, str(exc)) from None
            row = self.store.update_job(job_id, state="running" if not ex.paused else "paused")
            self.store.audit(role, f"node_{verb}", f"job:{job_id}/node:{node_id}")
        return self._job_event(row)

    def set_queue_paused(self, paused: bool, role: str, reason: str | None = None) -> None:
        with self.lock:
            self.queue_paused = paused
            self.queue_paused_reason = reason if paused else None
            self.store.audit(role, "queue_pause" if paused else "queue_resume", "queue")

    def on_estop(self) -> None:
        """The e-stop pauses the running job (the world already brakes the arm)."""
        with self.lock:
            if self.active is not None:
                row = self.get(self.active.id)
                if row.state == "running":
                    self.active.executor.pause()
                    self._job_event(
                        self.store.update_job(row.id, state="paused", error="paused by the e-stop")
                    )

    def _require(self, job_id: int, states: set[str], verb: str) -> JobRow:
        row = self.get(job_id)
        if row.state not in states:
            raise JobError(
                409,
                f"cannot {verb} job {job_id}: it is {row.state}; "
                f"allowed when {' or '.join(sorted(states))}",
            )
        return row

    # -- the loop thread -------------------------------------------------------------------------
    @property
    def waiting_on_workers(self) -> bool:
        a = self.active
        return a is not None and a.executor.waiting_on_workers

    def wait_for_workers(self, timeout_s: float) -> None:
        a = self.active
        if a is not None:
            a.executor.wait_for_workers(timeout_s)

    def tick(self) -> None:
        """One 50 Hz step of the job machinery, after the world advanced."""
        with self.lock:
            if self.active is None:
                self._start_next()
                return
            a = self.active
            self.tick_started_s = time.perf_counter()
            try:
                a.executor.step(self.world.now())
            finally:
                self.tick_started_s = None
            if self._protective is not None:
                self._settle_protective_stop(a)
            self._forward_events(a)
            row_state = self.get(a.id).state
            if a.executor.done:
                ok = a.executor.result is Status.SUCCESS
                self._job_event(self._finish("succeeded" if ok else "failed", None))
            elif a.executor.paused and row_state == "running":
                # Paused on a failure (on_failure="pause"): the operator decides what next.
                node = a.executor.paused_on
                self._job_event(
                    self.store.update_job(
                        a.id,
                        state="paused",
                        tree=a.executor.snapshot(),
                        error=f"paused on failed node {node}: {a.ctx.failure_detail or 'failed'}",
                    )
                )
            elif time.perf_counter() - a.last_saved_wall_s > TREE_SAVE_PERIOD_S:
                a.last_saved_wall_s = time.perf_counter()
                self.store.update_job(a.id, tree=a.executor.snapshot(), timings=a.ctx.timings)

    # -- the watchdog ---------------------------------------------------------------------------
    def protective_stop(self, reason: str, detail: str) -> int | None:
        """Stop the robot because the loop thread is stuck inside a tick; returns the paused
        job's id. Runs on the watchdog thread while the stuck tick holds `self.lock`, so it
        touches only what has its own lock: the world (the arm holds), the store (the job row,
        the audit log) and the event hub (an `executor` event with this reason). The loop
        thread pauses the executor itself when the tick returns (`_settle_protective_stop`)."""
        self.world.hold()
        self._protective = f"{reason}: {detail}"
        a = self.active
        job_id = None if a is None else a.id
        if job_id is not None:
            row = self.store.update_job_if(
                job_id, "running", state="paused", error=self._protective
            )
            if row is not None:
                self._job_event(row)
        self.store.audit(
            "system", reason, "robot" if job_id is None else f"job:{job_id}", {"detail": detail}
        )
        # The shape of the executor's own pause events, with this reason.
        self._publish(
            "executor",
            self.world.now(),
            {
                "state": "paused",
                "paused_on": None,
                "reason": reason,
                "detail": detail,
                "job_id": job_id,
            },
        )
        return job_id

    def _settle_protective_stop(self, a: ActiveJob) -> None:
        """The stuck tick has returned: keep the job paused, and undo whatever motion the
        rest of that tick commanded (the unblocked leaf may have started the next one)."""
        error, self._protective = self._protective, None
        if not a.executor.done:
            if not a.executor.paused:
                a.executor.pause()
            row = self.get(a.id)
            if row.state == "running":  # the stop raced a transition: settle it here
                self._job_event(self.store.update_job(a.id, state="paused", error=error))
        self.world.hold()

    def _start_next(self) -> None:
        if self.queue_paused or self.world.estopped:
            return
        row = self.store.next_queued()
        if row is None:
            return
        spec = self.catalog.get(row.task)
        ctx = TaskContext(self.world)
        try:
            tree = spec.build(spec.parse(row.params), ctx)
        except Exception as exc:  # a builder error fails the job, never the loop
            self._job_event(
                self.store.update_job(
                    row.id, state="failed", error=str(exc), finished_at=time.time()
                )
            )
            return
        ex = Executor(tree, clock=self.world, on_failure=row.on_failure, blackboard=ctx.blackboard)
        sub = ex.subscribe(maxsize=512)
        self.active = ActiveJob(row.id, ex, ctx, sub, self.world.now(), time.perf_counter())
        self._forward_events(self.active)
        self._job_event(
            self.store.update_job(row.id, state="running", started_at=time.time(), error=None)
        )

    def _forward_events(self, a: ActiveJob) -> None:
        hit: int | None = None
        for ev in a.sub.drain():
            data = ev["data"]
            if isinstance(data, dict):
                data = {**data, "job_id": a.id}
            self._publish(ev["type"], ev["t"], data)
            if a.breakpoints and ev["type"] == "tree_delta":
                for node_id, status, _ in ev["data"]["changes"]:
                    last = a.breakpoints.get(node_id)
                    if last is not None:
                        if last == "idle" and status != "idle" and hit is None:
                            hit = node_id
                        a.breakpoints[node_id] = str(status)
        if hit is not None and not a.executor.done and not a.executor.paused:
            self._break(a, hit)

    def _break(self, a: ActiveJob, node_id: int) -> None:
        """A breakpoint's node started during the last tick: pause before the next one."""
        name = a.executor.node(node_id).name
        a.executor.pause()
        t = self.world.now()
        self._publish(
            "log", t, {"message": f"breakpoint: paused at node {node_id} {name}", "job_id": a.id}
        )
        self._job_event(
            self.store.update_job(
                a.id, state="paused", error=f"paused at breakpoint on node {node_id} ({name})"
            )
        )

    def _finish(self, state: str, error: str | None) -> JobRow:
        a = self.active
        assert a is not None
        timings = {k: dict(v) for k, v in a.ctx.timings.items()}
        timings["total"] = {
            "sim_s": self.world.now() - a.sim_start_s,
            "wall_s": time.perf_counter() - a.wall_start_s,
        }
        result = dict(a.ctx.result)
        result["failure_reason"] = a.ctx.failure_reason if state == "failed" else None
        if state == "failed" and error is None:
            error = a.ctx.failure_detail or _first_error(a.executor.snapshot()) or "task failed"
        row = self.store.update_job(
            a.id,
            state=state,
            finished_at=time.time(),
            result=result,
            error=error,
            timings=timings,
            tree=a.executor.snapshot(),
        )
        a.executor.unsubscribe(a.sub)
        a.executor.close()
        self.active = None
        return row

    def shutdown(self) -> None:
        """Clean stop: the running job is interrupted with its progress kept."""
        with self.lock:
            if self.active is not None:
                self.active.executor.halt()
                self._job_event(self._finish("interrupted", "the server was stopped"))

    def _job_event(self, row: JobRow) -> JobRow:
        self._publish("job", self.world.now(), job_public(row))
        return row


def job_public(row: JobRow) -> dict[str, Any]:
    """The wire form of a job (also the `job` event's data)."""
    return {
        "id": row.id,
        "task": row.task,
        "params": row.params,
        "on_failure": row.on_failure,
        "state": row.state,
        "attempt": row.attempt,
        "created_at": row.created_at,
        "updated_at": row.updated_at,
        "started_at": row.started_at,
        "finished_at": row.finished_at,
        "result": row.result,
        "error": row.error,
        "timings": row.timings,
    }


def _errors(exc: ValidationError) -> str:
    parts = []
    for e in exc.errors():
        loc = ".".join(str(x) for x in e["loc"]) or "params"
        parts.append(f"{loc}: {e['msg']}")
    return "; ".join(parts)


def _first_error(snapshot: dict[str, Any]) -> str | None:
    stack = [snapshot.get("root", snapshot)]
    while stack:
        node = stack.pop()
        if not isinstance(node, dict):
            continue
        err = node.get("error")
        if err:
            return (
                f"{node.get('name')}: {err.get('message', err)}"
                if isinstance(err, dict)
                else str(err)
            )
        stack.extend(node.get("children", []) or [])
    return None
