"""Hypothesis strategies and the kingdon oracle for the algebra tests."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from kingdon import Algebra

from drake_grasp.cga import Multivector, motor_exp
from drake_grasp.cga.kernels import BITMAPS

ORACLE = Algebra(4, 1)

coefficient = st.floats(-10, 10, allow_nan=False, allow_infinity=False, width=64)
multivectors = arrays(np.float64, 32, elements=coefficient).map(Multivector)
points = arrays(np.float64, 3, elements=st.floats(-5, 5, allow_nan=False, width=64))
unit_vectors = points.filter(lambda v: np.linalg.norm(v) > 1e-3).map(
    lambda v: v / np.linalg.norm(v))
angles = st.floats(-np.pi, np.pi, allow_nan=False, width=64)


@st.composite
def motors(draw):
    """Random screw motors exp(B_E + t∧e∞), rotation up to 2π and translation to 5."""
    axis = draw(unit_vectors)
    angle = draw(st.floats(0, 2 * np.pi, width=64))
    t = draw(points)
    return motor_exp(bivector(-0.5 * angle * axis, t))


def bivector(b, t):
    """The motor bivector with dual vector b = B_E I_e and translation part t∧e∞."""
    return Multivector.from_blades({
        "e12": -b[2], "e13": b[1], "e23": -b[0],
        "e14": t[0], "e15": t[0], "e24": t[1], "e25": t[1], "e34": t[2], "e35": t[2],
    })


def to_oracle(A):
    """The kingdon multivector with the same coefficients (blade by bitmap)."""
    return ORACLE.multivector(values=list(A.values), keys=tuple(int(b) for b in BITMAPS))


def from_oracle(x):
    """Our dense coefficients of a kingdon multivector."""
    position = {int(b): i for i, b in enumerate(BITMAPS)}
    values = np.zeros(32)
    for key, value in zip(x.keys(), x.values()):
        values[position[key]] = float(value)
    return values


def random_rotation(rng):
    """A uniformly random rotation matrix (QR of a Gaussian, det fixed to +1)."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    return q if np.linalg.det(q) > 0 else -q


def axis_angle_matrix(axis, angle):
    """Rodrigues' rotation matrix, right-handed about the unit axis."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
