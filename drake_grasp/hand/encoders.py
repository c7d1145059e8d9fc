"""Converters between hand configurations in radians and Barrett encoder counts.

The only place where counts appear (docs/conventions.md). A configuration is
q = (spread, inner_1, inner_2, inner_3); counts are (spread motor, F1, F2, F3 motors).

- BH8-262, the paper's hand (eqs. 32-34 as read in paper-notes.md): inner angle in
  degrees = counts / 125 (the outer joint follows at counts / 375), spread angle in
  degrees = counts / 17.5.
- BH8-280 and BH8-282: 4096 counts per motor revolution, with gear ratios 125 (inner),
  375 (outer) and 17.5 (spread): inner [rad] = 2π counts / (4096 · 125).
"""

import numpy as np
from numpy.typing import ArrayLike

#: Encoder counts per radian of (spread, inner) for each supported model.
COUNTS_PER_RADIAN = {
    "BH8-262": np.array([17.5, 125.0]) * 180.0 / np.pi,
    "BH8-280": np.array([17.5, 125.0]) * 4096.0 / (2.0 * np.pi),
    "BH8-282": np.array([17.5, 125.0]) * 4096.0 / (2.0 * np.pi),   # same units as BH8-280
}


def _scale(model: str) -> np.ndarray:
    try:
        spread, inner = COUNTS_PER_RADIAN[model]
    except (KeyError, TypeError):
        raise ValueError(f"unknown hand model {model!r}; known: "
                         f"{sorted(COUNTS_PER_RADIAN)}") from None
    return np.array([spread, inner, inner, inner])


def _four_vector(x: ArrayLike, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if not x.shape or x.shape[-1] != 4:
        raise ValueError(f"{name} must have shape (..., 4); got {x.shape}")
    if not np.isfinite(x).all():
        index = tuple(int(i[0]) for i in np.nonzero(~np.isfinite(x)))
        raise ValueError(f"{name} has a non-finite entry {x[index]} at index {index}")
    return x


def to_counts(q: ArrayLike, model: str = "BH8-262") -> np.ndarray:
    """Encoder counts (..., 4) of a configuration q (..., 4) in radians (not rounded)."""
    return _four_vector(q, "q") * _scale(model)


def from_counts(counts: ArrayLike, model: str = "BH8-262") -> np.ndarray:
    """Configuration q (..., 4) in radians of encoder counts (..., 4)."""
    return _four_vector(counts, "counts") / _scale(model)
