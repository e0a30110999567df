"""The wire format: every request and response body, and every websocket event, as pydantic."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

JobState = Literal["queued", "running", "paused", "succeeded", "failed", "cancelled",
                   "interrupted"]


class Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid")


class JobCreate(Strict):
    task: str = Field(..., min_length=1, max_length=64, description="a task name from /api/tasks")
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
    scene: str = Field("bench", min_length=1, max_length=64)
    seed: int = Field(0, ge=0, le=2**31 - 1)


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


class EstopStatus(BaseModel):
    estop: bool
    t: float = Field(..., description="simulated time of the change [s]")


class ErrorBody(BaseModel):
    detail: str


class Event(BaseModel):
    """One websocket message on /api/events."""

    type: Literal["state", "tree", "tree_delta", "job", "announce", "log", "estop", "error",
                  "done"]
    t: float
    data: Any


AUTH_RESPONSES: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorBody, "description": "missing or invalid token"},
    403: {"model": ErrorBody, "description": "the token's role may not do this"},
}
