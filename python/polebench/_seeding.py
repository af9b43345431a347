"""Seeds as numpy's ``SeedSequence`` reads them, for the generators the Rust batch re-creates."""

from __future__ import annotations

from typing import List, Optional

import numpy as np


def entropy_words(seed: Optional[int]) -> List[int]:
    """``seed``'s little-endian 32-bit words (``0`` is ``[0]``).

    ``None`` draws fresh entropy from the operating system, as gymnasium does for an environment
    that is reset without ever having been seeded. Like gymnasium, only non-negative Python ints
    are seeds.
    """
    if seed is None:
        seed = np.random.SeedSequence().entropy
    if not isinstance(seed, int):
        raise ValueError(f"invalid seed: {seed!r} is a {type(seed).__name__} (expected a Python int >= 0)")
    if seed < 0:
        raise ValueError(f"invalid seed: {seed} (expected a Python int >= 0)")
    words = [seed & 0xFFFFFFFF]
    seed >>= 32
    while seed:
        words.append(seed & 0xFFFFFFFF)
        seed >>= 32
    return words
