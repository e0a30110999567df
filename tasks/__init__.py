"""The task library: leaf skills bound to a robot, composed task trees, the catalog, the judges.

A task (`Task`) is a named, parameterised tree builder with a strict pydantic params model and
the robot capabilities it needs; `CATALOG` (tasks/catalog.py) lists them. One module per task
(`tasks.home`, ..., `tasks.grasp`); skills are public in `tasks.skills`.
`build(params, TaskContext(world))` returns the tree; `run_task` runs one headless in fast mode.
"""

from ._catalog import Task, TaskCatalog, robot_capabilities
from ._context import PHASES, TaskContext
from ._errors import TargetError, TaskError
from ._runner import TaskOutcome, execute_in_world, run_task
from .catalog import CATALOG

__all__ = [
    "CATALOG",
    "PHASES",
    "TargetError",
    "Task",
    "TaskCatalog",
    "TaskContext",
    "TaskError",
    "TaskOutcome",
    "execute_in_world",
    "robot_capabilities",
    "run_task",
]
