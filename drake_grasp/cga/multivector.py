"""Dense multivectors of the conformal geometric algebra G(4,1).

Sections 2-3 of the paper. The basis vectors e1..e4 square to +1 and e5 to -1
(eq. 1, read as in paper-notes.md); e∞ = e4 + e5 and eo = ½(e5 - e4) (eqs. 3-4).
See docs/conventions.md for every sign choice.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable, Mapping
from typing import Any, NoReturn, Self, cast, overload

import numpy as np
from numpy.typing import ArrayLike

from . import kernels
from .validation import batch_location, first_index

_SCALAR_TYPES = (numbers.Number, np.number)
#: What selects along the batch axes: ``A[3]``, ``A[:, 0]``, ``A[mask]``.
_BatchIndex = int | np.integer | slice | np.ndarray | list[int] | tuple[Any, ...] | None


class Multivector:
    """A multivector of G(4,1), or an array of them.

    Parameters
    ----------
    values : (..., 32) array_like
        Coefficients in the order of :attr:`BLADES`; leading axes are batch axes and
        broadcast in every operation.

    Notes
    -----
    Operators: ``*`` geometric product, ``^`` outer product, ``|`` left contraction,
    ``~`` reverse, ``+`` and ``-``; a Python or numpy scalar, or an array of the batch
    shape, multiplies or divides each multivector (``2 * A``, ``A / norms``).
    ``A["e12"]`` is the array of ``e12`` coefficients; any other index selects along
    the batch axes (``A[3]``, ``A[:, 0]``).

    Examples
    --------
    >>> from drake_grasp.cga import e1, e2
    >>> print(e1 * e2 + 2)
    2 + 1 e12
    """

    #: Blade names in coefficient order: by grade, then lexicographic.
    BLADES = kernels.BLADES
    __slots__ = ("values",)
    # Make numpy defer to our reflected operators (``np.float64(2) * A``).
    __array_ufunc__ = None

    def __init__(self, values: ArrayLike) -> None:
        values = np.asarray(values, dtype=float)
        if values.ndim == 0 or values.shape[-1] != kernels.SIZE:
            raise ValueError(
                f"a Multivector needs values of shape (..., {kernels.SIZE}); got {values.shape}"
            )
        self.values = values

    # ---- construction -------------------------------------------------------
    @classmethod
    def from_blades(cls, coefficients: Mapping[str, ArrayLike]) -> Self:
        """Build from a mapping of blade names to coefficients (scalars or arrays).

        >>> Multivector.from_blades({"1": 2.0, "e12": [1.0, 3.0]}).shape
        (2,)
        """
        arrays = {kernels.blade_index(name): np.asarray(c, dtype=float)
                  for name, c in coefficients.items()}
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values())) if arrays else ()
        values = np.zeros(shape + (kernels.SIZE,))
        for index, array in arrays.items():
            values[..., index] = array
        return cls(values)

    @classmethod
    def scalar(cls, value: ArrayLike) -> Self:
        """A scalar multivector (or an array of them) with the value(s) ``value``."""
        value = np.asarray(value, dtype=float)
        values = np.zeros(value.shape + (kernels.SIZE,))
        values[..., 0] = value
        return cls(values)

    # ---- array protocol -----------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape (the shape of ``values`` without its last axis)."""
        return self.values.shape[:-1]

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("len() of a single Multivector")
        return self.shape[0]

    @overload
    def __getitem__(self, key: str) -> np.ndarray: ...

    @overload
    def __getitem__(self, key: _BatchIndex) -> Self: ...

    def __getitem__(self, key: str | _BatchIndex) -> np.ndarray | Self:
        if isinstance(key, str):
            return self.values[..., kernels.blade_index(key)].copy()
        if not isinstance(key, tuple):
            key = (key,)
        if any(k is Ellipsis for k in key):
            raise IndexError("Ellipsis indexing is not supported; index the batch axes")
        return type(self)(self.values[key + (slice(None),)])

    # ---- algebra ------------------------------------------------------------
    def __add__(self, other: Multivector | float | np.ndarray) -> Multivector:
        return Multivector(self.values + _coerce(other))

    __radd__ = __add__

    def __sub__(self, other: Multivector | float | np.ndarray) -> Multivector:
        return Multivector(self.values - _coerce(other))

    def __rsub__(self, other: float | np.ndarray) -> Multivector:
        return Multivector(_coerce(other) - self.values)

    def __neg__(self) -> Multivector:
        return Multivector(-self.values)

    def __pos__(self) -> Multivector:
        return Multivector(self.values)

    def __mul__(self, other: Multivector | float | np.ndarray) -> Multivector:
        if isinstance(other, Multivector):
            return Multivector(kernels.bilinear(self.values, other.values, kernels.S_GEOMETRIC))
        return Multivector(self.values * _scalar_factor(other))

    def __rmul__(self, other: float | np.ndarray) -> Multivector:
        return Multivector(self.values * _scalar_factor(other))

    def __truediv__(self, other: float | np.ndarray) -> Multivector:
        if isinstance(other, Multivector):
            raise TypeError("A / B is ambiguous for multivectors; write A * B.inverse()")
        return Multivector(self.values / _scalar_factor(other))

    def __xor__(self, other: Multivector | float | np.ndarray) -> Multivector:
        return Multivector(kernels.bilinear(self.values, _coerce(other), kernels.S_OUTER))

    def __rxor__(self, other: float | np.ndarray) -> Multivector:
        return Multivector(kernels.bilinear(_coerce(other), self.values, kernels.S_OUTER))

    def __or__(self, other: Multivector | float | np.ndarray) -> Multivector:
        return Multivector(
            kernels.bilinear(self.values, _coerce(other), kernels.S_LEFT_CONTRACTION)
        )

    def __ror__(self, other: float | np.ndarray) -> Multivector:
        return Multivector(
            kernels.bilinear(_coerce(other), self.values, kernels.S_LEFT_CONTRACTION)
        )

    def __invert__(self) -> Multivector:
        return Multivector(self.values * kernels.REVERSE_SIGNS)

    def reverse(self) -> Multivector:
        """The reverse Ã (``~A``): each k-blade times (-1)^(k(k-1)/2)."""
        return ~self

    def involute(self) -> Multivector:
        """The grade involution Â: each k-blade times (-1)^k."""
        return Multivector(self.values * kernels.INVOLUTION_SIGNS)

    def grade(self, k: int | Iterable[int]) -> Multivector:
        """The part of grade ``k`` (an int, or a tuple of ints for several grades)."""
        grades = (k,) if isinstance(k, (int, numbers.Integral)) else tuple(k)
        if not all(isinstance(g, numbers.Integral) and 0 <= g <= kernels.DIMENSION
                   for g in grades):
            raise ValueError(f"grades run from 0 to {kernels.DIMENSION}; got {k!r}")
        return Multivector(self.values * np.isin(kernels.GRADES, grades))

    @property
    def scalar_part(self) -> np.ndarray:
        """The scalar coefficient ⟨A⟩₀, as an array of the batch shape (a copy)."""
        return self.values[..., 0].copy()

    def dual(self) -> Multivector:
        """A I_c, the paper's dual (eqs. 9, 25-26). :meth:`undual` inverts it."""
        return Multivector(self.values[..., kernels.DUAL_SOURCE] * kernels.DUAL_SIGNS)

    def undual(self) -> Multivector:
        """A I_c⁻¹ = -A I_c, so that ``A.dual().undual()`` equals A."""
        return Multivector(-self.values[..., kernels.DUAL_SOURCE] * kernels.DUAL_SIGNS)

    def norm_squared(self) -> np.ndarray:
        """⟨A Ã⟩₀, which is negative for some blades of this indefinite metric."""
        return np.sum(self.values**2 * kernels.NORM_SIGNS, axis=-1)

    def norm(self) -> np.ndarray:
        """sqrt(|⟨A Ã⟩₀|); zero for null vectors such as points and e∞."""
        return np.sqrt(np.abs(self.norm_squared()))

    def normalized(self) -> Multivector:
        """A / norm(A). Raises ValueError where the norm is zero (a null value)."""
        norm = self.norm()
        scale = np.max(np.abs(self.values), axis=-1)
        null = ~(norm > 1e-12 * scale) | (scale == 0)
        if np.any(null):
            raise ValueError(
                f"cannot normalise a null multivector (norm 0){batch_location(null)}: "
                f"{self._describe(null)}"
            )
        return self / norm

    def inverse(self) -> Multivector:
        """The inverse A⁻¹ with A A⁻¹ = 1.

        For versors and blades (A Ã a non-zero scalar) it is Ã / (A Ã); any other
        invertible value is inverted through its left-multiplication matrix.

        Raises
        ------
        ValueError
            Where A has no inverse (for example a null vector, or 1 + e1), naming the
            first such batch index.
        """
        reverse = self.values * kernels.REVERSE_SIGNS
        product = kernels.bilinear(self.values, reverse, kernels.S_GEOMETRIC)
        scalar = product[..., 0]
        rest = np.max(np.abs(product[..., 1:]), axis=-1)
        # A versor or blade: A Ã is a non-zero scalar (relative to itself, since the
        # coefficients of e.g. a far translator are large while A Ã = 1).
        versor = (scalar != 0) & (rest <= 1e-12 * np.abs(scalar))
        if np.all(versor):
            return Multivector(reverse / scalar[..., None])
        matrix = kernels.left_multiplication_matrix(self.values)
        singular = ~(np.linalg.cond(matrix) < 1e12)
        if np.any(singular):
            raise ValueError(
                f"multivector is not invertible{batch_location(singular)}: "
                f"{self._describe(singular)}"
            )
        unit = np.zeros(matrix.shape[:-1])
        unit[..., 0] = 1.0
        return Multivector(np.linalg.solve(matrix, unit[..., None])[..., 0])

    # ---- display ------------------------------------------------------------
    def _describe(self, mask: np.ndarray) -> str:
        return str(self[first_index(mask)]) if self.shape else str(self)

    def __repr__(self) -> str:
        if self.shape:
            return f"{type(self).__name__}(shape={self.shape})"
        return f"{type(self).__name__}({self})"

    def __str__(self) -> str:
        if self.shape:
            return repr(self)
        terms = []
        for name, c in zip(self.BLADES, self.values):
            if c != 0:
                terms.append(f"{c:g}" if name == "1" else f"{c:g} {name}")
        return " + ".join(terms).replace("+ -", "- ") if terms else "0"


def _scalar_factor(value: object) -> Any:
    """A scalar, or an array of batch shape, as a factor for (..., 32) values."""
    if isinstance(value, _SCALAR_TYPES):
        return value
    if isinstance(value, np.ndarray):
        return value[..., None]
    _reject(value)


def _reject(value: object) -> NoReturn:
    raise TypeError(
        f"cannot combine a Multivector with {type(value).__name__}; use a Multivector, "
        "a scalar, or a numpy array of the batch shape"
    )


def _coerce(value: object) -> np.ndarray:
    """Values of a Multivector, or of a scalar multivector for a scalar or array."""
    if isinstance(value, Multivector):
        return value.values
    if isinstance(value, (_SCALAR_TYPES, np.ndarray)):
        # Any numbers.Number (a Fraction, say) converts as a float, though not typed ArrayLike.
        return Multivector.scalar(cast(ArrayLike, value)).values
    _reject(value)


def basis_blade(name: str) -> Multivector:
    """The unit basis blade called ``name``, for example ``basis_blade("e12")``."""
    return Multivector.from_blades({name: 1.0})


e1, e2, e3, e4, e5 = (basis_blade(f"e{i}") for i in range(1, 6))
#: Point at infinity, e4 + e5 (eq. 3).
einf = e4 + e5
#: Origin, ½(e5 - e4) (eq. 4).
eo = 0.5 * (e5 - e4)
#: Minkowski plane bivector E = e4 ∧ e5 = e∞ ∧ eo.
E = basis_blade("e45")
#: Euclidean pseudoscalar e1 e2 e3.
I_e = basis_blade("e123")
#: Conformal pseudoscalar I_e E = e12345.
I_c = basis_blade("e12345")
