"""The Blackboard: the paper's global data store that any behavior may read and write."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from typing import Any

_MISSING: Any = object()
_JSON_SCALARS = (str, int, float, bool, type(None))


def _check_key(key: object) -> str:
    if not isinstance(key, str):
        raise TypeError(f"blackboard keys are str, got {type(key).__name__} {key!r}")
    return key


def _jsonable(value: Any, depth: int = 0) -> Any:
    if isinstance(value, _JSON_SCALARS):
        return value
    if depth < 3 and isinstance(value, (list, tuple)):
        return [_jsonable(v, depth + 1) for v in value]
    if depth < 3 and isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {k: _jsonable(v, depth + 1) for k, v in value.items()}
    text = repr(value)
    return text if len(text) <= 200 else text[:197] + "..."


class Blackboard:
    """Named entries shared across a tree; safe to use from worker leaves and the server."""

    def __init__(self, entries: dict[str, Any] | None = None) -> None:
        self._lock = threading.Lock()
        self._data: dict[str, Any] = {}
        self.version = 0  # bumped on every write, so a UI can poll cheaply
        for key, value in (entries or {}).items():
            self.set(key, value)

    def set(self, key: str, value: Any) -> None:
        _check_key(key)
        with self._lock:
            self._data[key] = value
            self.version += 1

    def get(self, key: str, default: Any = _MISSING) -> Any:
        """The value under ``key``; a missing key raises KeyError naming the known keys."""
        _check_key(key)
        with self._lock:
            if key in self._data:
                return self._data[key]
            if default is not _MISSING:
                return default
            known = ", ".join(sorted(self._data)) or "none"
        raise KeyError(f"no blackboard entry {key!r}; known: {known}")

    def delete(self, key: str) -> None:
        self.get(key)  # same helpful KeyError
        with self._lock:
            self._data.pop(key, None)
            self.version += 1

    def keys(self) -> list[str]:
        with self._lock:
            return sorted(self._data)

    def snapshot(self) -> dict[str, Any]:
        """Entries as JSON-able values (anything else shown by its repr), for the UI."""
        with self._lock:
            items = list(self._data.items())
        return {k: _jsonable(v) for k, v in sorted(items)}

    def __getitem__(self, key: str) -> Any:
        return self.get(key)

    def __setitem__(self, key: str, value: Any) -> None:
        self.set(key, value)

    def __delitem__(self, key: str) -> None:
        self.delete(key)

    def __contains__(self, key: object) -> bool:
        _check_key(key)
        with self._lock:
            return key in self._data

    def __iter__(self) -> Iterator[str]:
        return iter(self.keys())

    def __len__(self) -> int:
        with self._lock:
            return len(self._data)

    def __repr__(self) -> str:
        return f"Blackboard({', '.join(self.keys())})"
