"""One motor at a time, in closed form on its eight coordinates as Python floats.

The functions of :mod:`drake_grasp.cga.versors` work on batches of motors with numpy;
on a single motor numpy's per-call overhead is most of their time. The controllers and
the estimators' inner loops make single calls by the thousand, so versors sends a
single Motor here: the same formulas (eqs. 18-20, and the closed-form exp and log of
:func:`~drake_grasp.cga.versors.motor_exp` and
:func:`~drake_grasp.cga.versors.motor_log`), written out on the coordinates
m = (s, B12, B13, B23, v1, v2, v3, q) of M = s + B_E + v∧e∞ + q e123∧e∞, and checked
against the dense products and kingdon (tests/cga/test_single.py). The product's
terms are those of the motor product table the dense algebra generates.
"""

import math

#: Below this angle the series of sinc and of (cos - sinc)/x² are used (here and in
#: versors).
SMALL_ANGLE = 1e-3

Coordinates = tuple[float, float, float, float, float, float, float, float]


def coordinates(values: list[float]) -> Coordinates:
    """The eight coordinates of a motor's dense values (32 floats)."""
    return (values[0], values[6], values[7], values[10], values[8], values[11],
            values[13], values[26])


def dense(m: Coordinates) -> list[float]:
    """The 32 dense values of motor coordinates m (v and q repeated on e_i5, e1235); of
    (0, B12, B13, B23, t1, t2, t3, 0), those of the motor bivector B_E + t∧e∞."""
    values = [0.0] * 32
    s, b12, b13, b23, v1, v2, v3, q = m
    values[0], values[6], values[7], values[10] = s, b12, b13, b23
    values[8] = values[9] = v1
    values[11] = values[12] = v2
    values[13] = values[14] = v3
    values[26] = values[27] = q
    return values


def product(a: Coordinates, b: Coordinates) -> Coordinates:
    """The coordinates of A B (B applied first), term by term as the product table."""
    as_, a12, a13, a23, av1, av2, av3, aq = a
    bs, b12, b13, b23, bv1, bv2, bv3, bq = b
    return (
        as_ * bs - a12 * b12 - a13 * b13 - a23 * b23,
        as_ * b12 + a12 * bs - a13 * b23 + a23 * b13,
        as_ * b13 + a12 * b23 + a13 * bs - a23 * b12,
        as_ * b23 - a12 * b13 + a13 * b12 + a23 * bs,
        (as_ * bv1 + a12 * bv2 + a13 * bv3 - a23 * bq
         + av1 * bs - av2 * b12 - av3 * b13 - aq * b23),
        (as_ * bv2 - a12 * bv1 + a13 * bq + a23 * bv3
         + av1 * b12 + av2 * bs - av3 * b23 + aq * b13),
        (as_ * bv3 - a12 * bq - a13 * bv1 - a23 * bv2
         + av1 * b13 + av2 * b23 + av3 * bs - aq * b12),
        (as_ * bq + a12 * bv3 - a13 * bv2 + a23 * bv1
         + av1 * b23 - av2 * b13 + av3 * b12 + aq * bs),
    )


def _sinc(x: float) -> float:
    if abs(x) < SMALL_ANGLE:
        return 1.0 - x * x / 6.0 + x ** 4 / 120.0
    return math.sin(x) / x


def _cos_minus_sinc_over_square(x: float) -> float:
    if abs(x) < SMALL_ANGLE:
        return -1.0 / 3.0 + x * x / 30.0
    return (math.cos(x) - math.sin(x) / x) / (x * x)


def exp(b12: float, b13: float, b23: float, t1: float, t2: float, t3: float) -> Coordinates:
    """exp(B) of B = B_E + t∧e∞ (B_E = a I_e, a = (b23, -b13, b12), φ = |a|):
    cos φ + sinc φ B_E + (sinc φ t + k(φ) (a·t) a)∧e∞ + sinc φ (a·t) e123∧e∞."""
    a1, a2, a3 = b23, -b13, b12
    phi = math.sqrt(a1 * a1 + a2 * a2 + a3 * a3)
    sinc = _sinc(phi)
    at = a1 * t1 + a2 * t2 + a3 * t3
    k = _cos_minus_sinc_over_square(phi) * at
    return (math.cos(phi), sinc * b12, sinc * b13, sinc * b23,
            sinc * t1 + k * a1, sinc * t2 + k * a2, sinc * t3 + k * a3, sinc * at)


def from_rotation(R: list[list[float]], t: list[float]) -> Coordinates:
    """The coordinates of the motor T(t) r(R) of a rotation matrix R (rows) and a
    translation t (versors.from_matrix's closed form): r's quaternion (w, x, y, z) by
    Shepperd's method, the row of its largest component, is the rotor w - (x, y, z) I_e,
    and T(t) = 1 - ½ t∧e∞."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
    trace = r00 + r11 + r22
    pivot = max(range(4), key=(trace, r00, r11, r22).__getitem__)
    if pivot == 0:
        q = (1 + trace, r21 - r12, r02 - r20, r10 - r01)
    elif pivot == 1:
        q = (r21 - r12, 1 + 2 * r00 - trace, r01 + r10, r02 + r20)
    elif pivot == 2:
        q = (r02 - r20, r01 + r10, 1 + 2 * r11 - trace, r12 + r21)
    else:
        q = (r10 - r01, r02 + r20, r12 + r21, 1 + 2 * r22 - trace)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = (value / norm for value in q)
    return product((1.0, 0.0, 0.0, 0.0, -0.5 * t[0], -0.5 * t[1], -0.5 * t[2], 0.0),
                   (w, -z, y, -x, 0.0, 0.0, 0.0, 0.0))


def normalize(m: Coordinates) -> Coordinates:
    """M (M M̃)^(-1/2) (versors.normalize_motor's closed form)."""
    s, b12, b13, b23, v1, v2, v3, q = m
    a1, a2, a3 = b23, -b13, b12
    S = s * s + b12 * b12 + b13 * b13 + b23 * b23
    k = -(s * q - (a1 * v1 + a2 * v2 + a3 * v3)) / S
    scale = 1.0 / math.sqrt(S)
    return (s * scale, b12 * scale, b13 * scale, b23 * scale, (v1 - k * a1) * scale,
            (v2 - k * a2) * scale, (v3 - k * a3) * scale, (q + k * s) * scale)


def log(m: Coordinates) -> tuple[float, float, float, float, float, float]:
    """(B12, B13, B23, t1, t2, t3) of the motor bivector B with exp(B) = ±M, of M
    normalised, its sign chosen so that its scalar part is ≥ 0 (versors.motor_log)."""
    s, b12, b13, b23, v1, v2, v3, q = normalize(m)
    if s < 0:
        s, b12, b13, b23, v1, v2, v3, q = -s, -b12, -b13, -b23, -v1, -v2, -v3, -q
    phi = math.atan2(math.sqrt(b12 * b12 + b13 * b13 + b23 * b23), s)
    sinc = _sinc(phi)
    b12, b13, b23 = b12 / sinc, b13 / sinc, b23 / sinc
    a1, a2, a3 = b23, -b13, b12
    k = _cos_minus_sinc_over_square(phi) * (q / sinc)
    return (b12, b13, b23, (v1 - k * a1) / sinc, (v2 - k * a2) / sinc, (v3 - k * a3) / sinc)


def rigid(m: Coordinates, tol: float = 1e-12) -> bool:
    """Whether M is a nonzero rigid motor: M M̃ a positive scalar (its e123∧e∞ part,
    2 (s q - a·v), zero to ``tol`` of the scale)."""
    s, b12, b13, b23, v1, v2, v3, q = m
    scale = s * s + b12 * b12 + b13 * b13 + b23 * b23
    return scale > 0.0 and abs(s * q - (b23 * v1 - b13 * v2 + b12 * v3)) <= tol * scale


def matrix(m: Coordinates) -> list[list[float]]:
    """The top three rows of M's homogeneous transform [R | t] for a rigid M
    (:func:`rigid`; versors.to_matrix's closed form): R the rotor's quaternion (s, -a)
    matrix and t from M r̃'s v coordinates, as :func:`act_on_vector` has them, each over
    σ = r r̃ (which removes a scale of M)."""
    s, b12, b13, b23, v1, v2, v3, q = m
    w, i, j, k = s, -b23, b13, -b12
    sigma = w * w + i * i + j * j + k * k
    u1 = -2 * (v1 * s + v2 * b12 + v3 * b13 + q * b23)
    u2 = -2 * (-v1 * b12 + v2 * s + v3 * b23 - q * b13)
    u3 = -2 * (-v1 * b13 - v2 * b23 + v3 * s + q * b12)
    return [[(w * w + i * i - j * j - k * k) / sigma, 2 * (i * j - w * k) / sigma,
             2 * (i * k + w * j) / sigma, u1 / sigma],
            [2 * (i * j + w * k) / sigma, (w * w - i * i + j * j - k * k) / sigma,
             2 * (j * k - w * i) / sigma, u2 / sigma],
            [2 * (i * k - w * j) / sigma, 2 * (j * k + w * i) / sigma,
             (w * w - i * i - j * j + k * k) / sigma, u3 / sigma]]


def act_on_vector(m: Coordinates, x: list[float]) -> list[float]:
    """M X M̃ for a grade-1 X of dense coefficients x = (e1, e2, e3, e4, e5) and a rigid
    M (:func:`rigid`).

    With M = T r (r = s + B_E its rotor, σ = r r̃, T = 1 - ½ t∧e∞) and X = x_E + α eo +
    β e∞: r X r̃ = σ (R x_E + α eo + β e∞), and T moves x_E to x_E + (x_E·t) e∞ and eo
    to eo + t + ½|t|² e∞. σR is the rotor's quaternion matrix (the quaternion
    (s, -a)) and σt = -2 (M r̃)'s v.
    """
    s, b12, b13, b23, v1, v2, v3, q = m
    w, i, j, k = s, -b23, b13, -b12                    # the quaternion (s, -a)
    sigma = w * w + i * i + j * j + k * k
    x1, x2, x3, x4, x5 = x
    alpha, beta = x5 - x4, 0.5 * (x4 + x5)
    # σ R x_E.
    r1 = ((w * w + i * i - j * j - k * k) * x1 + 2 * (i * j - w * k) * x2
          + 2 * (i * k + w * j) * x3)
    r2 = (2 * (i * j + w * k) * x1 + (w * w - i * i + j * j - k * k) * x2
          + 2 * (j * k - w * i) * x3)
    r3 = (2 * (i * k - w * j) * x1 + 2 * (j * k + w * i) * x2
          + (w * w - i * i - j * j + k * k) * x3)
    # u = σ t from M r̃'s v coordinates.
    u1 = -2 * (v1 * s + v2 * b12 + v3 * b13 + q * b23)
    u2 = -2 * (-v1 * b12 + v2 * s + v3 * b23 - q * b13)
    u3 = -2 * (-v1 * b13 - v2 * b23 + v3 * s + q * b12)
    e1, e2, e3 = r1 + alpha * u1, r2 + alpha * u2, r3 + alpha * u3
    new_alpha = sigma * alpha
    new_beta = (sigma * beta + (r1 * u1 + r2 * u2 + r3 * u3) / sigma
                + 0.5 * alpha * (u1 * u1 + u2 * u2 + u3 * u3) / sigma)
    return [e1, e2, e3, new_beta - 0.5 * new_alpha, new_beta + 0.5 * new_alpha]
