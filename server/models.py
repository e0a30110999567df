"""The wire format: every request and response body, and every websocket event, as pydantic."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

JobState = Literal["queued", "running", "paused", "succeeded", "failed", "cancelled", "interrupted"]


class Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")


def _catalog_names() -> Any:  # a JSON value for the schema
    from tasks import CATALOG

    return CATALOG.names()


def _scene_names() -> Any:
    from robot import SCENES

    return list(SCENES)


def _per_task_variants(schema: dict[str, Any]) -> None:
    """Document which params each task takes: one `oneOf` variant per catalog task."""
    from tasks import CATALOG

    schema["oneOf"] = [
        {
            "type": "object",
            "required": ["task", "params"]
            if t.params.model_fields
            and any(f.is_required() for f in t.params.model_fields.values())
            else ["task"],
            "properties": {"task": {"const": t.name}, "params": t.params_schema()},
        }
        for t in CATALOG
    ]


class JobCreate(Strict):
    """A job request. The schema documents each task's params; validation of the name and of
    `params` against the task's model happens on submit, so errors can name the valid choices."""

    model_config = ConfigDict(strict=True, extra="forbid", json_schema_extra=_per_task_variants)

    task: str = Field(
        ...,
        min_length=1,
        max_length=64,
        description="a task name from /api/tasks",
        json_schema_extra=lambda s: s.update(enum=_catalog_names()),
    )
    params: dict[str, Any] = Field(default_factory=dict)
    on_failure: Literal["fail", "pause"] = "fail"


class JobPublic(BaseModel):
    id: int
    task: str
    params: dict[str, Any]
    on_failure: str
    state: JobState
    attempt: int
    created_at: float
    updated_at: float
    started_at: float | None
    finished_at: float | None
    result: dict[str, Any] | None
    error: str | None
    timings: dict[str, Any] | None


class Health(BaseModel):
    status: Literal["ok", "stopped"]
    version: str
    sim_time: float
    estop: bool
    mode: Literal["realtime", "fast"]
    rtf: float


class TaskInfo(BaseModel):
    name: str
    title: str
    description: str
    params_schema: dict[str, Any]


class ExecutorStatus(BaseModel):
    paused: bool
    reason: str | None
    current_job: int | None


class SceneReset(Strict):
    scene: str = Field(
        "bench",
        min_length=1,
        max_length=64,
        json_schema_extra=lambda s: s.update(enum=_scene_names()),
    )
    seed: int = Field(0, ge=0, lt=2**63, description="any integer in [0, 2**63)")


class ObjectPose(BaseModel):
    pos: list[float]
    quat_wxyz: list[float]


class SceneObject(BaseModel):
    name: str
    pose: ObjectPose
    size: list[float]


class Scene(BaseModel):
    scene: str
    seed: int
    objects: list[SceneObject]


class CameraInfo(BaseModel):
    name: str
    width: int
    height: int
    kind: Literal["rgb", "depth"]
    depth_range_m: tuple[float, float] | None = Field(
        None, description="depth cameras: the [near, far] metres the colour map spans"
    )


class Detection(BaseModel):
    """A localised object projected into a camera image (pixels, origin top-left)."""

    name: str
    score: float
    box_px: tuple[float, float, float, float] = Field(..., description="u0, v0, u1, v1")
    outline_px: list[tuple[float, float]] = Field(
        ..., description="the object's box corners (8, in box order) in the image"
    )
    edges: list[tuple[int, int]] = Field(..., description="pairs of outline_px indices")


class BreakpointSet(Strict):
    on: bool


class Breakpoints(BaseModel):
    job_id: int
    breakpoints: list[int] = Field(..., description="node ids that pause the job when started")


class JointGroup(BaseModel):
    names: list[str]
    q: list[float] = Field(..., description="joint positions as measured [rad]")
    tau: list[float] | None = Field(None, description="actuator torques [N m]")


class ArmState(JointGroup):
    dq: list[float] = Field(..., description="joint velocities [rad/s]")
    tau: list[float] = Field(..., description="actuator torques [N m]")
    q_des: list[float] = Field(..., description="the controller's set point [rad]")
    mode: str = Field(..., description="the arm controller's mode (hold, track, brake, ...)")


class Wrench(BaseModel):
    force: list[float] = Field(..., description="what the hand exerts on the wrist [N]")
    torque: list[float] = Field(..., description="[N m]")


class EndEffector(BaseModel):
    pos: list[float] = Field(..., description="tool position in the world frame [m]")
    quat_wxyz: list[float]


class RobotStatePublic(BaseModel):
    """The robot's published state (also the `state` event's data). Fields a newer robot
    publishes beyond these pass through undescribed rather than being silently dropped."""

    model_config = ConfigDict(extra="allow")

    t: float = Field(..., description="simulated time [s]")
    arm: ArmState
    hand: JointGroup
    neck: JointGroup
    ft: Wrench
    tactile: dict[str, list[float]] = Field(..., description="pressure per pad cell [N]")
    ee: EndEffector
    estop: bool
    fixtures: dict[str, dict[str, Any]] = Field(
        default_factory=dict,
        description="each scene fixture's ground truth by name (the stapler's staples_driven, "
        "the flashlight's on, the phone's hook_pressed, ...); empty for a scene without",
    )


class EstopStatus(BaseModel):
    estop: bool
    t: float = Field(..., description="simulated time of the change [s]")


class ErrorBody(BaseModel):
    """Every error answer: one sentence for people, and field errors for programs."""

    detail: str
    errors: list[dict[str, Any]] | None = None


class Event(BaseModel):
    """One websocket message on /api/events."""

    type: Literal[
        "state",
        "tree",
        "tree_delta",
        "job",
        "announce",
        "log",
        "estop",
        "error",
        "executor",
        "done",
        "audio",
        "base",
        "safety",
    ]
    t: float
    data: Any


AUTH_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: {"model": ErrorBody, "description": "malformed request (e.g. a body that isn't text)"},
    401: {"model": ErrorBody, "description": "missing or invalid token"},
    403: {"model": ErrorBody, "description": "the token's role may not do this"},
    422: {"model": ErrorBody, "description": "invalid request"},
}
