"""Conformal points: the embedding of eq. (5) and its inverse."""

import numpy as np
from numpy.typing import ArrayLike

from .multivector import Multivector
from .validation import batch_location, euclidean, first_index

_E4, _E5 = 4, 5
_VECTOR = np.zeros(32, dtype=bool)
_VECTOR[1:6] = True


class Point(Multivector):
    """A conformal point X = x + ½|x|² e∞ + eo (eq. 5): a null vector with X·e∞ = -1."""

    __slots__ = ()

    @property
    def position(self) -> np.ndarray:
        """The Euclidean position, (..., 3)."""
        return down(self)


def up(x: ArrayLike) -> Point:
    """Embed Euclidean points as conformal points, eq. (5) of the paper.

    Parameters
    ----------
    x : (..., 3) array_like

    Returns
    -------
    Point
        Batch shape ``x.shape[:-1]``.

    Examples
    --------
    >>> from drake_grasp.cga import up, einf
    >>> float((up([1.0, 2.0, 3.0]) | einf).scalar_part)
    -1.0
    """
    x = euclidean(x, "x")
    half_square = 0.5 * np.sum(x * x, axis=-1)
    values = np.zeros(x.shape[:-1] + (32,))
    values[..., 1:4] = x
    values[..., _E4] = half_square - 0.5
    values[..., _E5] = half_square + 0.5
    return Point(values)


def point_weight(X: Multivector) -> np.ndarray:
    """-X·e∞, the weight of a conformal vector (1 for a normalised point), (...,) array."""
    values = X.values
    return values[..., _E5] - values[..., _E4]


def down(X: Multivector, tol: float = 1e-10) -> np.ndarray:
    """Euclidean position of a conformal point, normalising by -X·e∞.

    Parameters
    ----------
    X : Multivector
        Conformal points, any non-zero weight.
    tol : float
        Relative tolerance on what a finite point may not have: other grades (relative
        to its largest coefficient) and a non-null square (relative to 1 + |x|²).

    Returns
    -------
    (..., 3) array

    Raises
    ------
    ValueError
        Where X is not a finite point: not a vector, non-finite, zero weight (a point
        at infinity, a plane), or not null (a sphere). The message names the first
        such batch index.
    """
    if not isinstance(X, Multivector):
        raise TypeError(f"down() takes a Multivector; got {type(X).__name__}")
    values = X.values
    weight = point_weight(X)
    euclidean_size = np.max(np.abs(values[..., 1:4]), axis=-1)
    problems = [
        (~np.all(np.isfinite(values), axis=-1), "it has non-finite coefficients"),
        (np.max(np.abs(values[..., ~_VECTOR]), axis=-1) > tol * np.max(np.abs(values), axis=-1),
         "it is not a vector"),
        # The weight against the Euclidean part: zero for e∞ and planes, while a point
        # far away has large e∞ coefficients but a weight like any other point.
        (~(np.abs(weight) > 1e-12 * euclidean_size), "its weight -X·e∞ is zero (not a finite "
         "point)"),
    ]
    for bad, reason in problems:
        if np.any(bad):
            raise _not_a_point(X, bad, reason)
    x = values[..., 1:4] / weight[..., None]
    normalised = values[..., 1:6] / weight[..., None]
    square = np.sum(normalised[..., :4] ** 2, axis=-1) - normalised[..., 4] ** 2
    not_null = np.abs(square) > tol * (1.0 + np.sum(x * x, axis=-1))
    if np.any(not_null):
        raise _not_a_point(X, not_null, f"it is not null (X·X = {square[not_null].flat[0]:g} "
                           "after normalising; a sphere or plane?)")
    return x


def _not_a_point(X: Multivector, bad: np.ndarray, reason: str) -> ValueError:
    return ValueError(f"down(): value{batch_location(bad)} is not a finite point: {reason}; "
                      f"got {X[first_index(bad)]}")
