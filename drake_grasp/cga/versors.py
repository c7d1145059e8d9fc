"""Versors of rigid motion: reflections, translators, rotors and motors (eqs. 13-20).

A motor M is an even versor s + B_E + v∧e∞ + q e123∧e∞ (B_E a Euclidean bivector,
v a Euclidean vector) with M M̃ = 1; it moves any entity X to M X M̃. The product
M1 M2 applies M2 first, then M1, the same order as ``to_matrix(M1) @ to_matrix(M2)``.
Signs are fixed in docs/conventions.md.
"""

import numpy as np

from . import kernels
from .multivector import Multivector
from .validation import batch_location, euclidean, finite_scalars, unit

_INDEX = {name: kernels.blade_index(name) for name in kernels.BLADES}
#: The blades a motor may have: 1, e12, e13, e23, e_i4 and e_i5 (for e_i∧e∞), e1234, e1235.
MOTOR_BLADES = ("1", "e12", "e13", "e23", "e14", "e15", "e24", "e25", "e34", "e35",
                "e1234", "e1235")
_MOTOR_INDEX = np.array([_INDEX[name] for name in MOTOR_BLADES])
_NOT_MOTOR = np.ones(kernels.SIZE, dtype=bool)
_NOT_MOTOR[_MOTOR_INDEX] = False
# Pairs (e_i4, e_i5) and (e1234, e1235) that e∞ = e4 + e5 makes equal in a motor.
_INFINITY_PAIRS = np.array([[_INDEX["e14"], _INDEX["e15"]], [_INDEX["e24"], _INDEX["e25"]],
                            [_INDEX["e34"], _INDEX["e35"]], [_INDEX["e1234"], _INDEX["e1235"]]])
_EUCLIDEAN_BIVECTOR = np.array([_INDEX["e12"], _INDEX["e13"], _INDEX["e23"]])
_TRANSLATION = np.array([_INDEX["e14"], _INDEX["e24"], _INDEX["e34"]])
_SMALL_ANGLE = 1e-3


class Motor(Multivector):
    """A rigid-motion versor (eqs. 18-19). ``Motor * Motor`` is again a Motor.

    Every Motor this package returns is a motor by construction, so functions that
    take one skip the checks of :func:`as_motor`. ``Motor(values)`` trusts its caller;
    to check values of unknown origin, pass ``Multivector(values)`` to
    :func:`as_motor` (or to any function here that takes a motor).
    """

    __slots__ = ()

    def __mul__(self, other):
        product = super().__mul__(other)
        return Motor(product.values) if isinstance(other, Motor) else product

    def __invert__(self):
        return Motor(self.values * kernels.REVERSE_SIGNS)

    @property
    def matrix(self):
        """The homogeneous transform, (..., 4, 4); see :func:`to_matrix`."""
        return to_matrix(self)


def as_motor(M, name="M", tol=1e-9):
    """Check that ``M`` is a motor and return it as a :class:`Motor`.

    A :class:`Motor` is returned as it is; any other Multivector is checked.

    Raises
    ------
    ValueError
        Where M has blades a motor cannot have, unequal e_i4 and e_i5 parts (a
        transversion or dilation), or a rotor part of zero norm.
    """
    if not isinstance(M, Multivector):
        raise TypeError(f"{name} must be a Multivector; got {type(M).__name__}")
    if isinstance(M, Motor):
        return M
    values = M.values
    scale = np.max(np.abs(values), axis=-1)
    stray = np.max(np.abs(values[..., _NOT_MOTOR]), axis=-1)
    pairs = values[..., _INFINITY_PAIRS]
    unequal = np.max(np.abs(pairs[..., 0] - pairs[..., 1]), axis=-1)
    rotor_norm = values[..., 0] ** 2 + np.sum(values[..., _EUCLIDEAN_BIVECTOR] ** 2, axis=-1)
    for bad, reason in (
        (~np.all(np.isfinite(values), axis=-1), "has non-finite coefficients"),
        (stray > tol * scale, "has blades outside 1, e12, e13, e23, e_i∧e∞, e123∧e∞"),
        (unequal > tol * scale, "has e_i4 and e_i5 parts that differ (not built on e∞)"),
        (~(rotor_norm > (tol * scale) ** 2), "has a rotor part of zero norm"),
    ):
        if np.any(bad):
            raise ValueError(f"{name}{batch_location(bad)} is not a motor: it {reason}")
    return Motor(values)


def _scalar_plus(scalar, blades, coefficients):
    """Build s + Σ c_n blade_n with coefficients stacked on the last axis."""
    shape = np.broadcast_shapes(np.shape(scalar), coefficients.shape[:-1])
    values = np.zeros(shape + (kernels.SIZE,))
    values[..., 0] = scalar
    values[..., blades] = coefficients
    return Motor(values)


def translator(t):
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
    half = -0.5 * t
    return _scalar_plus(1.0, np.concatenate([_TRANSLATION, _TRANSLATION + 1]),
                        np.concatenate([half, half], axis=-1))


def _euclidean_bivector(vector):
    """Coefficients (e12, e13, e23) of the bivector v I_e for vectors v, (..., 3)."""
    return np.stack([vector[..., 2], -vector[..., 1], vector[..., 0]], axis=-1)


def _dual_vector(bivector):
    """The vector B I_e of Euclidean bivectors given as (e12, e13, e23), (..., 3)."""
    return np.stack([-bivector[..., 2], bivector[..., 1], -bivector[..., 0]], axis=-1)


def rotor(axis, angle):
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
    return _scalar_plus(np.cos(half), _EUCLIDEAN_BIVECTOR,
                        -np.sin(half)[..., None] * _euclidean_bivector(axis))


def motor(line, angle):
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
    """
    angle = finite_scalars(angle, "angle")
    half = 0.5 * angle
    values = -np.sin(half)[..., None] * line.values
    values[..., 0] += np.cos(half)
    return Motor(values)


def sandwich(V, X):
    """V X Ṽ, the action of a versor V on an entity X (eqs. 18, 20).

    With V a Motor, the result keeps the type of X (a Point stays a Point, a Line a
    Line), since motors keep every entity's normalisation. For reflections in a plane
    use :func:`reflect`.
    """
    values = kernels.bilinear(
        kernels.bilinear(V.values, X.values, kernels.S_GEOMETRIC),
        V.values * kernels.REVERSE_SIGNS,
        kernels.S_GEOMETRIC,
    )
    if isinstance(V, Motor):
        return type(X)(values)
    return Multivector(values)


def reflect(plane, X):
    """Reflection of X in a plane, eq. (13), as π X̂ π⁻¹.

    The paper writes π Q π⁻¹; for an odd versor such as a plane, the grade involution
    X̂ keeps the orientation of the result (a point keeps weight +1). The two differ
    by (-1)^grade(X), the same geometric entity.
    """
    values = kernels.bilinear(
        kernels.bilinear(plane.values, X.involute().values, kernels.S_GEOMETRIC),
        plane.inverse().values,
        kernels.S_GEOMETRIC,
    )
    return type(X)(values)


def chain(*motors):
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


def _sinc(x):
    small = np.abs(x) < _SMALL_ANGLE
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0 + x**4 / 120.0, np.sin(safe) / safe)


def _cos_minus_sinc_over_square(x):
    """(cos x - sin x / x) / x², with its series near 0."""
    small = np.abs(x) < _SMALL_ANGLE
    safe = np.where(small, 1.0, x)
    exact = (np.cos(safe) - np.sin(safe) / safe) / (safe * safe)
    return np.where(small, -1.0 / 3.0 + x * x / 30.0, exact)


def motor_exp(B):
    """exp(B) for a motor bivector B = B_E + t∧e∞, in closed form.

    With b = B_E I_e (so B_E = -b I_e) and φ = |b|:

        exp(B) = cos φ + sinc φ B_E + (sinc φ t + k(φ) (b·t) b)∧e∞ - sinc φ (b·t) e123∧e∞,

    where k(φ) = (cos φ - sinc φ)/φ²; series branches near φ = 0, so pure
    translations and tiny angles are exact. ``rotor(a, θ) = motor_exp(-θ/2 a I_e)``.

    Parameters
    ----------
    B : Multivector
        Only the blades e12, e13, e23 and e_i∧e∞ (equal e_i4 and e_i5 parts).

    Returns
    -------
    Motor
    """
    values = B.values
    scale = np.max(np.abs(values), axis=-1)
    allowed = np.zeros(kernels.SIZE, dtype=bool)
    allowed[np.concatenate([_EUCLIDEAN_BIVECTOR, _INFINITY_PAIRS[:3].ravel()])] = True
    pairs = values[..., _INFINITY_PAIRS[:3]]
    bad = (np.max(np.abs(values[..., ~allowed]), axis=-1) > 1e-12 * scale) | (
        np.max(np.abs(pairs[..., 0] - pairs[..., 1]), axis=-1) > 1e-12 * scale)
    bad |= ~np.all(np.isfinite(values), axis=-1)
    if np.any(bad):
        raise ValueError(f"motor_exp(){batch_location(bad)}: B is not a finite motor bivector B_E + t∧e∞")
    bivector = values[..., _EUCLIDEAN_BIVECTOR]
    t = values[..., _TRANSLATION]
    b = _dual_vector(bivector)
    phi = np.linalg.norm(b, axis=-1)
    sinc = _sinc(phi)
    bt = np.sum(b * t, axis=-1)
    v = sinc[..., None] * t + (_cos_minus_sinc_over_square(phi) * bt)[..., None] * b
    out = np.zeros(values.shape)
    out[..., 0] = np.cos(phi)
    out[..., _EUCLIDEAN_BIVECTOR] = sinc[..., None] * bivector
    out[..., _TRANSLATION] = v
    out[..., _TRANSLATION + 1] = v
    out[..., _INFINITY_PAIRS[3]] = (-sinc * bt)[..., None]
    return Motor(out)


def motor_log(M):
    """The motor bivector B with motor_exp(B) = ±M, inverse of :func:`motor_exp`.

    M is normalised first. The sign of M is chosen so that its scalar part is ≥ 0,
    which gives the screw of smallest rotation (|B_E| = θ/2 ≤ π/2); a rotation by
    exactly π has two equal answers and either is returned.

    Returns
    -------
    Multivector
        Blades e12, e13, e23, e_i4 and e_i5 only.
    """
    values = normalize_motor(M).values
    values = np.where((values[..., 0] < 0)[..., None], -values, values)
    bivector_part = values[..., _EUCLIDEAN_BIVECTOR]
    sin_phi = np.linalg.norm(bivector_part, axis=-1)
    phi = np.arctan2(sin_phi, values[..., 0])
    sinc = _sinc(phi)
    bivector = bivector_part / sinc[..., None]
    b = _dual_vector(bivector)
    bt = -values[..., _INDEX["e1234"]] / sinc
    v = values[..., _TRANSLATION]
    t = (v - (_cos_minus_sinc_over_square(phi) * bt)[..., None] * b) / sinc[..., None]
    out = np.zeros(values.shape)
    out[..., _EUCLIDEAN_BIVECTOR] = bivector
    out[..., _TRANSLATION] = t
    out[..., _TRANSLATION + 1] = t
    return Multivector(out)


def normalize_motor(M):
    """Restore M M̃ = 1 after long chains: M (M M̃)^(-1/2).

    For a motor, M M̃ = S + T with S a positive scalar and T a multiple of
    e123∧e∞, so (S + T)^(-1/2) = S^(-1/2) (1 - T / (2S)) exactly (T² = 0).

    Raises
    ------
    ValueError
        Where M is not a motor (see :func:`as_motor`).
    """
    M = as_motor(M)
    values = M.values
    norm = kernels.bilinear(values, values * kernels.REVERSE_SIGNS, kernels.S_GEOMETRIC)
    S = norm[..., 0]
    factor = np.zeros(values.shape[:-1] + (kernels.SIZE,))
    factor[..., 0] = 1.0 / np.sqrt(S)
    factor[..., _INFINITY_PAIRS[3]] = (-norm[..., _INDEX["e1234"]] / (2.0 * S**1.5))[..., None]
    return Motor(kernels.bilinear(values, factor, kernels.S_GEOMETRIC))


def _sandwich_matrix_kernel():
    """Matrix K with [R | t | σ] = (m ⊗ m) K for the motor coefficients m.

    Column (r, c) of the first 12 holds the e_r coefficient of e_a X_c ẽ_b for the
    row (a, b), where X_c runs over e1, e2, e3 (giving the columns of σR) and eo
    (giving σt): M e_c M̃ has Euclidean part σ R e_c and M eo M̃ = σ up(t). The last
    column gives the scale σ = ⟨M M̃⟩₀. Built once from the product tables.
    """
    basis = np.eye(kernels.SIZE)
    inputs = [basis[_INDEX[n]] for n in ("e1", "e2", "e3")] + [
        0.5 * (basis[_INDEX["e5"]] - basis[_INDEX["e4"]])]
    count = len(MOTOR_BLADES)
    kernel = np.zeros((count, count, 13))
    for a, ia in enumerate(_MOTOR_INDEX):
        for c, X in enumerate(inputs):
            left = kernels.bilinear(basis[ia], X, kernels.S_GEOMETRIC)
            for b, ib in enumerate(_MOTOR_INDEX):
                right = basis[ib] * kernels.REVERSE_SIGNS
                product = kernels.bilinear(left, right, kernels.S_GEOMETRIC)
                kernel[a, b, c:12:4] = product[1:4]
        kernel[a, a, 12] = kernels.NORM_SIGNS[ia]
    return kernel.reshape(count * count, 13)


_MATRIX_KERNEL = _sandwich_matrix_kernel()


def _scaled_rigid_parts(M):
    """σ [R | t], (..., 3, 4), and σ = ⟨M M̃⟩₀, (...), of motor M."""
    m = as_motor(M).values[..., _MOTOR_INDEX]
    outer = (m[..., :, None] * m[..., None, :]).reshape(m.shape[:-1] + (-1,))
    entries = outer @ _MATRIX_KERNEL
    return entries[..., :12].reshape(m.shape[:-1] + (3, 4)), entries[..., 12]


def to_matrix(M):
    """The homogeneous transform of a motor, (..., 4, 4).

    ``to_matrix(M) @ [x, 1]`` equals ``[down(M up(x) M̃), 1]``, and
    ``to_matrix(A * B) == to_matrix(A) @ to_matrix(B)``. A positive scale of M is
    removed; M is taken as rigid (use :func:`normalize_motor` after long chains).
    """
    scaled, scale = _scaled_rigid_parts(M)
    T = np.zeros(scale.shape + (4, 4))
    T[..., :3, :] = scaled / scale[..., None, None]
    T[..., 3, 3] = 1.0
    return T


def _quaternion_from_rotation(R):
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


def from_matrix(T, tol=1e-6):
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
    w, x, y, z = np.moveaxis(_quaternion_from_rotation(R), -1, 0)
    rotation = _scalar_plus(w, _EUCLIDEAN_BIVECTOR, np.stack([-z, y, -x], axis=-1))
    return translator(T[..., :3, 3]) * rotation


def transform_points(M, x):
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
    # Column by column: numpy broadcasts a (3,) addend over (N, 3) slowly.
    for i in range(3):
        out[..., i] += scaled[i, 3] / scale
    return out


__all__ = [
    "Motor", "MOTOR_BLADES", "as_motor", "translator", "rotor", "motor", "sandwich",
    "reflect", "chain", "motor_exp", "motor_log", "normalize_motor", "to_matrix",
    "from_matrix", "transform_points",
]
