"""One router per resource."""

from . import cameras, events, executor, jobs, robot, scene, system, tasks

ROUTERS = [
    system.router,
    tasks.router,
    jobs.router,
    robot.router,
    scene.router,
    cameras.router,
    executor.router,
    events.router,
]

__all__ = ["ROUTERS"]
