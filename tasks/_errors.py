"""The task package's errors."""

from __future__ import annotations


class TaskError(ValueError):
    """Unknown task names and invalid task parameters."""


class TargetError(TaskError):
    """A skill's target that can't be used (a plan missing from the blackboard, a malformed
    path): the leaf fails with reason ``invalid_target``. Anything else a leaf raises is a bug
    and ends the task as an error."""
