"""One router per resource."""

from ..replay import job_router as replay_router
from . import cameras, events, executor, jobs, nav, robot, scene, system, tasks

ROUTERS = [
    system.router,
    tasks.router,
    jobs.router,
    robot.router,
    scene.router,
    cameras.router,
    executor.router,
    nav.router,
    events.router,
    replay_router,  # GET /api/jobs/{id}/replay...: a finished job's recording
]

__all__ = ["ROUTERS"]
