"""Tasks and the catalog type: named, parameterised tree builders with strict params models."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

from behaviors import Node

from ._context import TaskContext
from ._errors import TaskError

Builder = Callable[[Any, TaskContext], Node]


@dataclass(frozen=True)
class Task:
    """A task: `build(params, ctx)` returns the behavior tree that does it.

    `requires` names the robot capabilities its tree uses ("arm", "hand", "neck",
    "depth_camera", ...; see `robot_capabilities`): a scene whose robot lacks one can't run it.
    """

    name: str
    title: str
    description: str
    params: type[BaseModel]
    build: Builder
    requires: frozenset[str] = frozenset({"arm"})

    def params_schema(self) -> dict[str, Any]:
        return self.params.model_json_schema()

    def parse(self, params: dict[str, Any] | None) -> BaseModel:
        """Validated params (pydantic's ValidationError on bad input)."""
        return self.params.model_validate(params or {})


class TaskCatalog:
    """Tasks by snake_case name, in the order given."""

    def __init__(self, tasks: Iterable[Task] = ()) -> None:
        self._tasks: dict[str, Task] = {}
        for task in tasks:
            self.register(task)

    def register(self, task: Task) -> Task:
        if task.name in self._tasks:
            raise TaskError(f"task {task.name!r} is already registered")
        self._tasks[task.name] = task
        return task

    def get(self, name: str) -> Task:
        if name not in self._tasks:
            raise TaskError(f"unknown task {name!r}; known: {', '.join(self._tasks)}")
        return self._tasks[name]

    def names(self) -> list[str]:
        return list(self._tasks)

    def __iter__(self) -> Iterator[Task]:
        return iter(self._tasks.values())

    def __contains__(self, name: object) -> bool:
        return name in self._tasks
