"""Seeds: one range everywhere, and narrower per-library seeds derived from it by hashing.

A seed is any integer in [0, 2**63) (DESIGN.md "Robot and world"). Libraries that want fewer
bits (open3d's `utility.random.seed` takes 32) and independent streams per purpose get theirs
from `derive_seed(seed, *labels, bits=...)`: SHA-256 of the seed and the labels. Hashing, not
truncation (`seed % 2**32`), so seeds that differ only in their high bits still give unrelated
streams, and `seed + i` arithmetic can't make two purposes share one stream.
"""

from __future__ import annotations

import hashlib

import numpy as np

from ._errors import ConfigurationError

SEED_LIMIT = 2**63  # seeds are in [0, SEED_LIMIT): SQLite's INTEGER and numpy's int64 hold them


def check_seed(seed: object) -> int:
    """A seed as an int; a bool, a non-integer or one outside [0, 2**63) is a ConfigurationError."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ConfigurationError(
            f"seed must be an integer in [0, 2**63), got {type(seed).__name__} {seed!r}"
        )
    if not 0 <= int(seed) < SEED_LIMIT:
        raise ConfigurationError(f"seed must be an integer in [0, 2**63), got {seed!r}")
    return int(seed)


def derive_seed(seed: int, *labels: str | int, bits: int = 32) -> int:
    """An integer in [0, 2**bits) determined by `seed` and `labels` (SHA-256, then the top bits).

    Labels name the purpose ("table_plane", a view index, an object name); the same seed with
    other labels gives an independent seed. Each part is written with its type and length so
    ("ab", "c") and ("a", "bc") never collide. `seed` may be any non-negative int (callers
    that offset a seed per view, `seed + i`, may step past 2**63).
    """
    if isinstance(bits, bool) or not isinstance(bits, int) or not 1 <= bits <= 256:
        raise ConfigurationError(f"derive_seed: bits must be an int in [1, 256], got {bits!r}")
    h = hashlib.sha256(b"bartop-seed\x00")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ConfigurationError(f"derive_seed: seed must be a non-negative int, got {seed!r}")
    for part in (int(seed), *labels):
        if isinstance(part, bool) or not isinstance(part, str | int | np.integer):
            raise ConfigurationError(
                f"derive_seed: labels must be str or int, got {type(part).__name__} {part!r}"
            )
        text = (f"s{part}" if isinstance(part, str) else f"i{int(part)}").encode()
        h.update(len(text).to_bytes(8, "big") + text)
    return int.from_bytes(h.digest(), "big") >> (256 - bits)
