"""Versors of rigid motion: reflections, translators, rotors and motors (eqs. 13-20).

A motor M = s + B_E + v∧e∞ + q e123∧e∞ (B_E a Euclidean bivector, v a Euclidean
vector) with M M̃ = 1 moves any entity X to M X M̃. Its eight *motor coordinates*
(s, B_E's e12, e13, e23, v, q) hold all of it: the dense form repeats v on e_i4 and
e_i5, and q on e1234 and e1235. Functions here compute on the coordinates, which keeps
large translations exact (no cancelling e4/e5 pairs). The product M1 M2 applies M2
first, then M1, the same order as ``to_matrix(M1) @ to_matrix(M2)``. Signs are fixed
in docs/conventions.md.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar, overload

import numpy as np
from numpy.typing import ArrayLike

from . import kernels, single
from .kernels import (EUCLIDEAN_BIVECTOR, INFINITY_PSEUDOSCALAR, INFINITY_VECTOR,
                      bivector_from_vector, vector_from_bivector)
from .multivector import Multivector
from .validation import batch_location, euclidean, finite_scalars, unit

if TYPE_CHECKING:
    from .entities import Line, Plane

_M = TypeVar("_M", bound=Multivector)

#: Dense positions of the motor coordinates (s, e12, e13, e23, e14, e24, e34, e1234).
COORDINATES = np.concatenate([[0], EUCLIDEAN_BIVECTOR, INFINITY_VECTOR, [INFINITY_PSEUDOSCALAR]])
#: Dense positions that repeat coordinates 4-7 (e15, e25, e35, e1235).
_PARTNERS = COORDINATES[4:] + 1


def _mask(positions: ArrayLike) -> np.ndarray:
    """Dense positions ``positions`` and, for those of coordinates 4-7, their partners."""
    positions = np.asarray(positions)
    mask = np.zeros(kernels.SIZE, dtype=bool)
    mask[positions] = True
    mask[_PARTNERS[np.isin(COORDINATES[4:], positions)]] = True
    return mask


_MOTOR_MASK = _mask(COORDINATES)
_BIVECTOR_MASK = _mask(np.r_[EUCLIDEAN_BIVECTOR, INFINITY_VECTOR])
_NOT_BIVECTOR = tuple(int(i) for i in np.flatnonzero(~_BIVECTOR_MASK))


class Motor(Multivector):
    """A rigid-motion versor (eqs. 18-19). ``Motor * Motor`` is again a Motor.

    Every Motor this package returns is a motor by construction, so functions that
    take one skip the checks of :func:`as_motor`. ``Motor(values)`` trusts its caller;
    to check values of unknown origin, pass ``Multivector(values)`` to
    :func:`as_motor` (or to any function here that takes a motor).
    """

    __slots__ = ()

    @overload
    def __mul__(self, other: Motor) -> Motor: ...

    @overload
    def __mul__(self, other: Multivector | float | np.ndarray) -> Multivector: ...

    def __mul__(self, other: Multivector | float | np.ndarray) -> Multivector:
        if isinstance(other, Motor):
            return _motor_product(self, other)
        return super().__mul__(other)

    def __invert__(self) -> Motor:
        return Motor(self.values * kernels.REVERSE_SIGNS)


def coordinates(M: Multivector) -> np.ndarray:
    """The motor coordinates (s, B12, B13, B23, v1, v2, v3, q), (..., 8), of M."""
    return M.values[..., COORDINATES]


def from_coordinates(m: np.ndarray) -> Motor:
    """The Motor of motor coordinates m, (..., 8)."""
    values = np.zeros(m.shape[:-1] + (kernels.SIZE,))
    values[..., COORDINATES] = m
    values[..., _PARTNERS] = m[..., 4:]
    return Motor(values)


def _motor_product_table() -> np.ndarray:
    """Table P (64, 8) with coordinates(A B) = (a ⊗ b) P, from the dense products of
    the basis motors. Products of two e∞ terms are exactly zero here, where the dense
    product computes them as cancelling pairs of size |t|² (and loses precision)."""
    basis = from_coordinates(np.eye(8)).values
    table = np.zeros((8, 8, 8))
    for a in range(8):
        for b in range(8):
            product = kernels.bilinear(basis[a], basis[b], kernels.S_GEOMETRIC)
            table[a, b] = product[COORDINATES]
    return table.reshape(64, 8)


def _single(m: single.Coordinates) -> Motor:
    """The Motor of one motor's coordinates given as Python floats."""
    return Motor(np.array(single.dense(m)))


def _one_motor(M: Multivector) -> single.Coordinates | None:
    """The coordinates of M if it is one nonzero Motor (which :mod:`.single` takes), else
    None (the batched path)."""
    if not isinstance(M, Motor) or M.values.ndim != 1:
        return None
    m = single.coordinates(M.values.tolist())
    return m if any(m[:4]) else None


def _motor_product(A: Motor, B: Motor) -> Motor:
    """A B for two Motors, on their coordinates (exact for large translations)."""
    if A.values.ndim == 1 and B.values.ndim == 1:
        return _single(single.product(single.coordinates(A.values.tolist()),
                                      single.coordinates(B.values.tolist())))
    a, b = coordinates(A), coordinates(B)
    outer = (a[..., :, None] * b[..., None, :]).reshape(np.broadcast_shapes(
        a.shape[:-1], b.shape[:-1]) + (64,))
    return from_coordinates(outer @ _MOTOR_PRODUCT)


def _structure_problems(values: np.ndarray, allowed: np.ndarray, what: str,
                        tol: float) -> list[tuple[np.ndarray, str]]:
    """(mask, reason) pairs where values are not finite, have blades outside the
    boolean mask ``allowed``, or have unequal e_i4 / e_i5 (e1234 / e1235) parts."""
    scale = np.max(np.abs(values), axis=-1)
    stray = np.max(np.abs(values[..., ~allowed]), axis=-1)
    unequal = np.max(np.abs(values[..., COORDINATES[4:]] - values[..., _PARTNERS]), axis=-1)
    return [
        (~np.isfinite(scale), "has non-finite coefficients"),
        (stray > tol * scale, f"has blades outside those of {what}"),
        (unequal > tol * scale, "has e_i4 and e_i5 parts that differ (not built on e∞)"),
    ]


def as_motor(M: Multivector, name: str = "M", tol: float = 1e-9) -> Motor:
    """Check that ``M`` is a rigid motor and return it as a :class:`Motor`.

    A :class:`Motor` is returned as it is; any other Multivector is checked. Any
    positive scale (M M̃ = S > 0) is accepted; :func:`normalize_motor` removes it.

    Raises
    ------
    ValueError
        Where M has blades a motor cannot have, unequal e_i4 and e_i5 parts (a
        transversion or dilation), a rotor part of zero norm, or an e123∧e∞ part of
        M M̃ (it would not be rigid).
    """
    if not isinstance(M, Multivector):
        raise TypeError(f"{name} must be a Multivector; got {type(M).__name__}")
    if isinstance(M, Motor):
        return M
    values = M.values
    problems = _structure_problems(values, _MOTOR_MASK, "a motor (1, e12, e13, e23, "
                                   "e_i∧e∞, e123∧e∞)", tol)
    m = values[..., COORDINATES]
    S = np.sum(m[..., :4] ** 2, axis=-1)
    rigid_residual = np.abs(_rigidity(m))
    rigid_scale = np.abs(m[..., 0] * m[..., 7]) + np.sqrt(
        np.sum(m[..., 1:4] ** 2, axis=-1) * np.sum(m[..., 4:7] ** 2, axis=-1))
    problems += [
        (~(S > tol**2 * np.max(np.abs(values), axis=-1) ** 2), "has a rotor part of zero norm"),
        (rigid_residual > tol * rigid_scale + 1e-300, "is not rigid (M M̃ has an e123∧e∞ part)"),
    ]
    for bad, reason in problems:
        if np.any(bad):
            raise ValueError(f"{name}{batch_location(bad)} is not a motor: it {reason}")
    return Motor(values)


def _rigidity(m: np.ndarray) -> np.ndarray:
    """Half the e123∧e∞ coordinate of M M̃: s q - a·v with B_E = a I_e (0 if rigid)."""
    a = vector_from_bivector(m[..., 1:4])
    return m[..., 0] * m[..., 7] - np.sum(a * m[..., 4:7], axis=-1)


def translator(t: ArrayLike) -> Motor:
    """Translator that moves points by +t, eqs. (14-15).

    T = 1 - ½ t e∞. The paper writes 1 + ½ a e∞; with our e∞, eo and the sandwich
    T X T̃ that one moves points by -a (docs/conventions.md).

    Parameters
    ----------
    t : (..., 3) array_like

    Returns
    -------
    Motor
    """
    t = euclidean(t, "t")
    m = np.zeros(t.shape[:-1] + (8,))
    m[..., 0] = 1.0
    m[..., 4:7] = -0.5 * t
    return from_coordinates(m)


def rotor(axis: ArrayLike, angle: ArrayLike) -> Motor:
    """Rotation by ``angle`` about ``axis`` through the origin, eq. (17).

    R = cos(θ/2) - sin(θ/2) â I_e = exp(-θ/2 â I_e), right-handed about â.

    Parameters
    ----------
    axis : (..., 3) array_like
        Any non-zero length; normalised here.
    angle : (...) array_like
        Radians.

    Returns
    -------
    Motor
    """
    axis = unit(axis, "axis")
    half = 0.5 * finite_scalars(angle, "angle")
    bivector = -np.sin(half)[..., None] * bivector_from_vector(axis)
    m = np.zeros(np.broadcast_shapes(half.shape, axis.shape[:-1]) + (8,))
    m[..., 0] = np.cos(half)
    m[..., 1:4] = bivector
    return from_coordinates(m)


def rotation_matrix(axis: ArrayLike, angle: ArrayLike) -> np.ndarray:
    """The rotation matrices (..., 3, 3) of ``angle`` about ``axis`` through the origin:
    the rotor of eq. (17) as a matrix (right-handed about the unit axis).

    Parameters
    ----------
    axis : (..., 3) array_like
        Any non-zero length; normalised here.
    angle : (...) array_like
        Radians.

    Examples
    --------
    >>> import numpy as np
    >>> bool(np.allclose(rotation_matrix([0, 0, 1], np.pi / 2) @ [1, 0, 0], [0, 1, 0]))
    True
    """
    return to_matrix(rotor(axis, angle))[..., :3, :3]


def _line_values(line: Multivector, tol: float = 1e-9) -> np.ndarray:
    """The values of a unit dual line, checked: line blades only, |a| = 1, a ⟂ m."""
    if not isinstance(line, Multivector):
        raise TypeError(f"line must be a Line; got {type(line).__name__}")
    values = line.values
    problems = _structure_problems(values, _BIVECTOR_MASK, "a line (e12, e13, e23, e_i∧e∞)",
                                   tol)
    a = vector_from_bivector(values[..., EUCLIDEAN_BIVECTOR])
    moment = values[..., INFINITY_VECTOR]
    length = np.linalg.norm(a, axis=-1)
    problems += [
        (~(np.abs(length - 1) <= tol), "does not have a unit direction (normalise it)"),
        (~(np.abs(np.sum(a * moment, axis=-1)) <= tol * (1 + np.linalg.norm(moment, axis=-1))),
         "is not a line: its direction and moment are not orthogonal"),
    ]
    for bad, reason in problems:
        if np.any(bad):
            raise ValueError(f"line{batch_location(bad)} {reason}")
    return values


def motor(line: Line, angle: ArrayLike) -> Motor:
    """Rotation by ``angle`` about a CGA line, eqs. (18-19).

    M = T R T̃ = cos(θ/2) - sin(θ/2) L = exp(-θ/2 L), with L the unit dual line of
    :class:`~drake_grasp.cga.entities.Line`; the rotation is right-handed about the
    line's direction (from p to q for ``line_through(p, q)``).

    Parameters
    ----------
    line : Line
        Unit dual line (as every Line constructor returns).
    angle : (...) array_like
        Radians.

    Returns
    -------
    Motor

    Raises
    ------
    ValueError
        If ``line`` is not a finite unit line (for example the NaN line of parallel
        planes, or a line scaled by 2).
    """
    values = _line_values(line)
    half = 0.5 * finite_scalars(angle, "angle")
    values = -np.sin(half)[..., None] * values
    values[..., 0] += np.cos(half)
    return Motor(values)


@overload
def sandwich(V: Motor, X: _M) -> _M: ...


@overload
def sandwich(V: Multivector, X: Multivector) -> Multivector: ...


def sandwich(V: Multivector, X: Multivector) -> Multivector:
    """V X Ṽ, the action of a versor V on an entity X (eqs. 18, 20).

    With V a Motor, the result keeps the type of X (a Point stays a Point, a Line a
    Line); a motor with M M̃ = 1 keeps every entity's normalisation (a motor of scale
    S multiplies X by S). Motors act through kernels generated from the product
    tables, grade by grade (M X M̃ is quadratic in M's coordinates and linear in X);
    any other versor through two dense products. For reflections use :func:`reflect`.
    """
    if isinstance(V, Motor):
        if V.values.ndim == 1 and X.values.ndim == 1:
            x = X.values.tolist()
            m = single.coordinates(V.values.tolist())
            # Grade 1 alone (a point, a plane, a sphere) and a rigid motor.
            if not any(x[:1] + x[6:]) and single.rigid(m):
                values = np.zeros(kernels.SIZE)
                values[1:6] = single.act_on_vector(m, x[1:6])
                return type(X)(values)
        return type(X)(_motor_action(coordinates(V), X.values))
    values = kernels.bilinear(
        kernels.bilinear(V.values, X.values, kernels.S_GEOMETRIC),
        V.values * kernels.REVERSE_SIGNS,
        kernels.S_GEOMETRIC,
    )
    return Multivector(values)


def _motor_action_kernels() -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per grade g, the matrix K_g (64, n_g²) with (M X M̃)_g = X_g · ((m ⊗ m) K_g)."""
    basis = from_coordinates(np.eye(8)).values
    blades = np.eye(kernels.SIZE)
    left = kernels.bilinear(basis[:, None, :], blades[None, :, :], kernels.S_GEOMETRIC)
    right = (basis * kernels.REVERSE_SIGNS)[None, :, None, :]
    full = kernels.bilinear(left[:, None, :, :], right, kernels.S_GEOMETRIC)  # (a, b, i, j)
    result = {}
    for grade in range(kernels.DIMENSION + 1):
        index = np.flatnonzero(kernels.GRADES == grade)
        block = full[:, :, index][:, :, :, index]
        result[grade] = (index, block.reshape(64, index.size * index.size))
    return result


def _motor_action(m: np.ndarray, values: np.ndarray) -> np.ndarray:
    """M X M̃ for motor coordinates m (..., 8) and dense X (..., 32), grade by grade."""
    outer = (m[..., :, None] * m[..., None, :]).reshape(m.shape[:-1] + (64,))
    batch = np.broadcast_shapes(m.shape[:-1], values.shape[:-1])
    out = np.zeros(batch + (kernels.SIZE,))
    present = np.any(values != 0, axis=tuple(range(values.ndim - 1)))
    for grade, (index, kernel) in _ACTION_KERNELS.items():
        if not present[index].any():
            continue
        matrix = (outer @ kernel).reshape(m.shape[:-1] + (index.size, index.size))
        out[..., index] = np.einsum("...i,...ij->...j", values[..., index], matrix)
    return out


def reflect(plane: Plane, X: _M) -> _M:
    """Reflection of X in a plane, eq. (13), as π X̂ π⁻¹ (the twisted sandwich).

    The paper writes π Q π⁻¹; the grade involution X̂ makes the map an
    outermorphism, so a direct entity (a point, circle or point pair) comes out as
    the one through the reflected points (a point keeps weight +1). A dual entity
    (a plane, line or sphere) is the same geometric entity with the opposite
    orientation to the one built from the reflected points: a reflection reverses the
    pseudoscalar (a line's direction is the mirror image of the old one, reversed).
    The two forms differ by (-1)^grade(X).
    """
    values = kernels.bilinear(
        kernels.bilinear(plane.values, X.involute().values, kernels.S_GEOMETRIC),
        plane.inverse().values,
        kernels.S_GEOMETRIC,
    )
    return type(X)(values)


def chain(*motors: Multivector) -> Motor:
    """The product M1 M2 ⋯ Mn of a kinematic chain, eq. (20).

    Applying the result with :func:`sandwich` applies Mn first and M1 last, as
    M1 ⋯ Mn X M̃n ⋯ M̃1.
    """
    if not motors:
        raise ValueError("chain() needs at least one motor")
    result = as_motor(motors[0], "motors[0]")
    for n, M in enumerate(motors[1:], start=1):
        result = result * as_motor(M, f"motors[{n}]")
    return result


def _sinc(x: np.ndarray) -> np.ndarray:
    small = np.abs(x) < single.SMALL_ANGLE
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0 + x**4 / 120.0, np.sin(safe) / safe)


def _cos_minus_sinc_over_square(x: np.ndarray) -> np.ndarray:
    """(cos x - sin x / x) / x², with its series near 0."""
    small = np.abs(x) < single.SMALL_ANGLE
    safe = np.where(small, 1.0, x)
    exact = (np.cos(safe) - np.sin(safe) / safe) / (safe * safe)
    return np.where(small, -1.0 / 3.0 + x * x / 30.0, exact)


def motor_exp(B: Multivector) -> Motor:
    """exp(B) for a motor bivector B = B_E + t∧e∞, in closed form.

    With B_E = a I_e and φ = |a|:

        exp(B) = cos φ + sinc φ B_E + (sinc φ t + k(φ) (a·t) a)∧e∞ + sinc φ (a·t) e123∧e∞,

    where k(φ) = (cos φ - sinc φ)/φ²; series branches near φ = 0 make pure
    translations and tiny angles exact. ``rotor(â, θ) = motor_exp(-θ/2 â I_e)`` and
    ``translator(t) = motor_exp(-½ t∧e∞)``.

    Parameters
    ----------
    B : Multivector
        Only the blades e12, e13, e23 and e_i∧e∞ (equal e_i4 and e_i5 parts).

    Returns
    -------
    Motor
    """
    values = B.values
    if values.ndim == 1:
        b = values.tolist()
        scale = max(map(abs, b))
        if (math.isfinite(sum(b))
                and max(abs(b[i]) for i in _NOT_BIVECTOR) <= 1e-12 * scale
                and max(abs(b[i] - b[i + 1]) for i in (8, 11, 13)) <= 1e-12 * scale):
            return _single(single.exp(b[6], b[7], b[10], b[8], b[11], b[13]))
    for bad, reason in _structure_problems(values, _BIVECTOR_MASK,
                                           "a motor bivector (e12, e13, e23, e_i∧e∞)", 1e-12):
        if np.any(bad):
            raise ValueError(f"motor_exp(){batch_location(bad)}: B {reason}")
    bivector = values[..., EUCLIDEAN_BIVECTOR]
    t = values[..., INFINITY_VECTOR]
    a = vector_from_bivector(bivector)
    phi = np.linalg.norm(a, axis=-1)
    sinc = _sinc(phi)
    at = np.sum(a * t, axis=-1)
    m = np.zeros(values.shape[:-1] + (8,))
    m[..., 0] = np.cos(phi)
    m[..., 1:4] = sinc[..., None] * bivector
    m[..., 4:7] = sinc[..., None] * t + (_cos_minus_sinc_over_square(phi) * at)[..., None] * a
    m[..., 7] = sinc * at
    return from_coordinates(m)


def twist_motor(twist: ArrayLike) -> Motor:
    """The motor of a rigid-body twist (ω, v), (..., 6): exp(-½ (ω I_e + v∧e∞)).

    It moves points as the matrix exponential of the twist does,
    ``to_matrix(twist_motor(ξ)) == expm([[ω]×, v], [0, 0]])``; for a small step,
    x ↦ x + ω × x + v. This is the update a Gauss-Newton step in the algebra makes.
    """
    twist = np.asarray(twist, dtype=float)
    if twist.shape[-1:] != (6,) or not np.all(np.isfinite(twist)):
        raise ValueError(f"twist must be finite with shape (..., 6); got {twist.shape}")
    if twist.ndim == 1:                     # B = -½ (ω I_e + v∧e∞) on coordinates
        w1, w2, w3, v1, v2, v3 = twist.tolist()
        return _single(single.exp(-0.5 * w3, 0.5 * w2, -0.5 * w1, -0.5 * v1, -0.5 * v2,
                                  -0.5 * v3))
    values = np.zeros(twist.shape[:-1] + (kernels.SIZE,))
    values[..., EUCLIDEAN_BIVECTOR] = bivector_from_vector(-0.5 * twist[..., :3])
    values[..., INFINITY_VECTOR] = -0.5 * twist[..., 3:]
    values[..., INFINITY_VECTOR + 1] = -0.5 * twist[..., 3:]
    return motor_exp(Multivector(values))


def motor_log(M: Multivector) -> Multivector:
    """The motor bivector B with motor_exp(B) = ±M, inverse of :func:`motor_exp`.

    M is normalised first. The sign of M is chosen so that its scalar part is ≥ 0,
    which gives the screw of smallest rotation (|B_E| = θ/2 ≤ π/2); a rotation by
    exactly π has two equal answers and either is returned.

    Returns
    -------
    Multivector
        Blades e12, e13, e23, e_i4 and e_i5 only.
    """
    one = _one_motor(M)
    if one is not None:
        return Multivector(np.array(single.dense((0.0, *single.log(one), 0.0))))
    m = coordinates(normalize_motor(M))
    m = np.where((m[..., 0] < 0)[..., None], -m, m)
    sin_phi = np.linalg.norm(m[..., 1:4], axis=-1)
    phi = np.arctan2(sin_phi, m[..., 0])
    sinc = _sinc(phi)
    bivector = m[..., 1:4] / sinc[..., None]
    a = vector_from_bivector(bivector)
    at = m[..., 7] / sinc
    t = (m[..., 4:7] - (_cos_minus_sinc_over_square(phi) * at)[..., None] * a) / sinc[..., None]
    out = np.zeros(m.shape[:-1] + (kernels.SIZE,))
    out[..., EUCLIDEAN_BIVECTOR] = bivector
    out[..., INFINITY_VECTOR] = t
    out[..., INFINITY_VECTOR + 1] = t
    return Multivector(out)


def normalize_motor(M: Multivector) -> Motor:
    """Restore M M̃ = 1 after long chains: M (M M̃)^(-1/2), in closed form.

    For a motor, M M̃ = S + T with S = s² + |B_E|² and T = 2 (s q - a·v) e123∧e∞
    (B_E = a I_e), so (S + T)^(-1/2) = S^(-1/2) (1 - T / (2S)) exactly (T² = 0), and
    M (k e123∧e∞) = k (s e123∧e∞ - a∧e∞).

    Raises
    ------
    ValueError
        Where M is not a motor (see :func:`as_motor`).
    """
    one = _one_motor(M)
    if one is not None:
        return _single(single.normalize(one))
    m = coordinates(as_motor(M))
    S = np.sum(m[..., :4] ** 2, axis=-1)
    k = -_rigidity(m) / S
    a = vector_from_bivector(m[..., 1:4])
    out = m.copy()
    out[..., 4:7] -= k[..., None] * a
    out[..., 7] += k * m[..., 0]
    return from_coordinates(out / np.sqrt(S)[..., None])


def _sandwich_matrix_kernel() -> np.ndarray:
    """Matrix K with [σR | σt | σ] = (m ⊗ m) K for the motor coordinates m, (64, 13).

    Column (r, c) holds the e_r coefficient of E_a X_c Ẽ_b for the row (a, b), where
    E_a is the basis motor of coordinate a and X_c runs over e1, e2, e3 (giving the
    columns of σR) and eo (giving σt): M e_c M̃ has Euclidean part σ R e_c and
    M eo M̃ = σ up(t). The last column gives σ = s² + |B_E|². Built once from the
    product tables.
    """
    basis = from_coordinates(np.eye(8)).values
    unit_vectors = np.eye(kernels.SIZE)
    inputs = [unit_vectors[kernels.blade_index(n)] for n in ("e1", "e2", "e3")] + [
        0.5 * (unit_vectors[kernels.E5] - unit_vectors[kernels.E4])]
    kernel = np.zeros((8, 8, 3, 4))
    for a in range(8):
        for c, X in enumerate(inputs):
            left = kernels.bilinear(basis[a], X, kernels.S_GEOMETRIC)
            for b in range(8):
                right = basis[b] * kernels.REVERSE_SIGNS
                kernel[a, b, :, c] = kernels.bilinear(left, right, kernels.S_GEOMETRIC)[1:4]
    scale = np.zeros((8, 8))
    scale[range(4), range(4)] = 1.0
    return np.concatenate([kernel.reshape(64, 12), scale.reshape(64, 1)], axis=1)


_MATRIX_KERNEL = _sandwich_matrix_kernel()
_MOTOR_PRODUCT = _motor_product_table()
_ACTION_KERNELS = _motor_action_kernels()


def _scaled_rigid_parts(M: Multivector) -> tuple[np.ndarray, np.ndarray]:
    """σ [R | t], (..., 3, 4), and σ = s² + |B_E|², (...), of motor M."""
    m = coordinates(as_motor(M))
    outer = (m[..., :, None] * m[..., None, :]).reshape(m.shape[:-1] + (64,))
    entries = outer @ _MATRIX_KERNEL
    return entries[..., :12].reshape(m.shape[:-1] + (3, 4)), entries[..., 12]


def to_matrix(M: Multivector) -> np.ndarray:
    """The homogeneous transform of a motor, (..., 4, 4).

    ``to_matrix(M) @ [x, 1]`` equals ``[down(M up(x) M̃), 1]``, and
    ``to_matrix(A * B) == to_matrix(A) @ to_matrix(B)``. A positive scale of M is
    removed.
    """
    m = _one_motor(M)
    if m is not None and single.rigid(m):
        return np.array(single.matrix(m) + [[0.0, 0.0, 0.0, 1.0]])
    scaled, scale = _scaled_rigid_parts(M)
    T = np.zeros(scale.shape + (4, 4))
    T[..., :3, :] = scaled / scale[..., None, None]
    T[..., 3, 3] = 1.0
    return T


def _quaternion_from_rotation(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of rotation matrices (..., 3, 3), Shepperd's method."""
    trace = np.trace(R, axis1=-2, axis2=-1)
    diagonal = np.diagonal(R, axis1=-2, axis2=-1)
    candidates = np.stack([
        np.stack([1 + trace, R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                  R[..., 1, 0] - R[..., 0, 1]], axis=-1),
        np.stack([R[..., 2, 1] - R[..., 1, 2], 1 + 2 * diagonal[..., 0] - trace,
                  R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0]], axis=-1),
        np.stack([R[..., 0, 2] - R[..., 2, 0], R[..., 0, 1] + R[..., 1, 0],
                  1 + 2 * diagonal[..., 1] - trace, R[..., 1, 2] + R[..., 2, 1]], axis=-1),
        np.stack([R[..., 1, 0] - R[..., 0, 1], R[..., 0, 2] + R[..., 2, 0],
                  R[..., 1, 2] + R[..., 2, 1], 1 + 2 * diagonal[..., 2] - trace], axis=-1),
    ], axis=-2)
    # Each row is 4 q_i q; take the row with the largest q_i for accuracy.
    pivot = np.argmax(np.concatenate([trace[..., None], diagonal], axis=-1), axis=-1)
    best = np.take_along_axis(candidates, pivot[..., None, None], axis=-2)[..., 0, :]
    return best / np.linalg.norm(best, axis=-1, keepdims=True)


def _rigid_transform(T: list[list[float]], tol: float) -> bool:
    """Whether one 4x4 transform (rows) is finite and rigid within ``tol``: the checks
    :func:`from_matrix` makes, on floats (a transform that fails takes the batched path,
    which names the failure)."""
    if not all(math.isfinite(value) for row in T for value in row):
        return False
    if max(abs(a - b) for a, b in zip(T[3], (0.0, 0.0, 0.0, 1.0))) > tol:
        return False
    R = [row[:3] for row in T[:3]]
    for i in range(3):
        for j in range(3):
            dot = R[i][0] * R[j][0] + R[i][1] * R[j][1] + R[i][2] * R[j][2]
            if not abs(dot - (i == j)) <= tol:
                return False
    (a, b, c), (d, e, f), (g, h, k) = R
    return a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g) >= 0


def from_matrix(T: ArrayLike, tol: float = 1e-6) -> Motor:
    """The motor of homogeneous transforms T, (..., 4, 4); inverse of :func:`to_matrix`.

    Raises
    ------
    ValueError
        Where T is not a rigid transform (bottom row not [0, 0, 0, 1], rotation not
        orthonormal within ``tol``, or a reflection).
    """
    T = np.asarray(T, dtype=float)
    if T.ndim < 2 or T.shape[-2:] != (4, 4):
        raise ValueError(f"T must have shape (..., 4, 4); got {T.shape}")
    if T.ndim == 2 and _rigid_transform(T.tolist(), tol):
        rows = T.tolist()
        return _single(single.from_rotation([row[:3] for row in rows[:3]],
                                            [row[3] for row in rows[:3]]))
    R = T[..., :3, :3]
    finite = np.all(np.isfinite(T), axis=(-2, -1))
    if not np.all(finite):
        raise ValueError(f"from_matrix(){batch_location(~finite)}: T has non-finite entries")
    error = np.max(np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)), axis=(-2, -1))
    for bad, reason in (
        (np.max(np.abs(T[..., 3, :] - [0, 0, 0, 1]), axis=-1) > tol,
         "its bottom row is not [0, 0, 0, 1]"),
        (~(error <= tol), "its rotation block is not orthonormal"),
        (np.linalg.det(R) < 0, "its rotation block is a reflection (det < 0)"),
    ):
        if np.any(bad):
            raise ValueError(f"from_matrix(){batch_location(bad)}: T is not a rigid transform: {reason}")
    quaternion = _quaternion_from_rotation(R)
    m = np.zeros(quaternion.shape[:-1] + (8,))
    m[..., 0] = quaternion[..., 0]
    # The rotor s + B_E has B_E = -(x, y, z) I_e for the quaternion (s, x, y, z).
    m[..., 1:4] = -bivector_from_vector(quaternion[..., 1:])
    return translator(T[..., :3, 3]) * from_coordinates(m)


def transform_points(M: Multivector, x: ArrayLike) -> np.ndarray:
    """Apply motor M to Euclidean points, fast: the same as down(M up(x) M̃).

    Parameters
    ----------
    M : Motor
        A single motor, or a batch broadcasting against ``x.shape[:-1]``.
    x : (..., 3) array_like

    Returns
    -------
    (..., 3) array
    """
    x = euclidean(x, "x")
    scaled, scale = _scaled_rigid_parts(M)
    if scale.ndim:
        rt = scaled / scale[..., None, None]
        return np.einsum("...ij,...j->...i", rt[..., :3], x) + rt[..., 3]
    if x.ndim == 1:
        return (scaled[:, :3] @ x + scaled[:, 3]) / scale
    out = x @ (scaled[:, :3].T / scale)
    # Column by column: numpy adds a (3,) array to an (N, 3) one several times slower.
    for i in range(3):
        out[:, i] += scaled[i, 3] / scale
    return out


__all__ = [
    "Motor", "COORDINATES", "coordinates", "from_coordinates", "as_motor", "translator",
    "rotor", "rotation_matrix", "motor", "sandwich", "reflect", "chain", "motor_exp", "motor_log",
    "normalize_motor", "to_matrix", "from_matrix", "transform_points",
]
