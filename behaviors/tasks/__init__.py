"""The task library: leaf skills bound to the robot and the catalog of composed tasks.

A task is a named, parameterised tree builder (`Task`) with a strict pydantic params model;
`CATALOG` holds them by name. `build(params, TaskContext(world))` returns the tree to execute;
`run_task` runs one headless in fast mode.
"""

# Importing a task module registers its tasks in CATALOG.
from . import _grasp_tasks, _motion_tasks, _perception_tasks, _reactive_skills  # noqa: F401
from ._catalog import CATALOG, Task, TaskCatalog, TaskError
from ._context import PHASES, TaskContext
from ._runner import TaskOutcome, execute_in_world, run_task

__all__ = [
    "CATALOG",
    "PHASES",
    "Task",
    "TaskCatalog",
    "TaskContext",
    "TaskError",
    "TaskOutcome",
    "execute_in_world",
    "run_task",
]
