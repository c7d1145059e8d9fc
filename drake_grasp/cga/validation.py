"""Checks on the arrays that enter the algebra, with errors that name the bad value."""

import numpy as np
from numpy.typing import ArrayLike


def euclidean(x: ArrayLike, name: str, last: int = 3) -> np.ndarray:
    """``x`` as a float array of shape (..., last), finite everywhere.

    Raises
    ------
    ValueError
        For a wrong last axis, or NaN or infinite entries (naming the first one).
    """
    array = np.asarray(x, dtype=float)
    if not array.shape or array.shape[-1] != last:
        raise ValueError(f"{name} must have shape (..., {last}); got {array.shape}")
    _reject_non_finite(array, name)
    return array


def _reject_non_finite(array: np.ndarray, name: str) -> None:
    if not np.isfinite(array).all():
        index = first_index(~np.isfinite(array))
        raise ValueError(f"{name} has a non-finite entry {array[index]}"
                         + (f" at index {index}" if array.ndim else ""))


def finite_scalars(x: ArrayLike, name: str) -> np.ndarray:
    """``x`` as a finite float array of any shape (angles, radii, distances)."""
    array = np.asarray(x, dtype=float)
    _reject_non_finite(array, name)
    return array


def first_index(mask: ArrayLike) -> int | tuple[int, ...]:
    """The first True position of a boolean array, as an int or a tuple (() if 0-d)."""
    mask = np.asarray(mask)
    if mask.ndim == 0:
        return ()
    index = tuple(int(i[0]) for i in np.nonzero(mask))
    return index[0] if len(index) == 1 else index


def batch_location(mask: ArrayLike) -> str:
    """" at batch index i" for the first True entry of ``mask``, or "" if it is 0-d."""
    return f" at batch index {first_index(mask)}" if np.ndim(mask) else ""


def unit(x: ArrayLike, name: str) -> np.ndarray:
    """``x`` (..., 3) normalised to unit length; ValueError where its length is zero."""
    x = euclidean(x, name)
    # Scale by the largest component first, so huge and tiny vectors stay finite.
    largest = np.max(np.abs(x), axis=-1, keepdims=True)
    if np.any(largest == 0):
        raise ValueError(f"{name} has zero length{batch_location(largest[..., 0] == 0)}")
    scaled = x / largest
    return scaled / np.linalg.norm(scaled, axis=-1, keepdims=True)
