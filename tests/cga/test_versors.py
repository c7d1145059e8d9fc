"""Reflections, translators, rotors and motors against numpy rotation matrices."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from drake_grasp.cga import (
    Motor, Multivector, as_motor, chain, down, e1, from_matrix, line, line_through, motor,
    motor_exp, motor_log, normalize_motor, plane, reflect, rotor, sandwich, to_matrix,
    transform_points, translator, twist_motor, up,
)

from .strategies import angles, axis_angle_matrix, bivector, motors, points, random_rotation, unit_vectors


def apply(T, x):
    return T[:3, :3] @ x + T[:3, 3]


@given(points, points)
def test_translator_moves_points_by_plus_t(t, x):
    np.testing.assert_allclose(down(sandwich(translator(t), up(x))), x + t, atol=1e-10)


@given(unit_vectors, angles, points)
def test_rotor_is_right_handed_about_its_axis(axis, angle, x):
    expected = axis_angle_matrix(axis, angle) @ x
    np.testing.assert_allclose(down(sandwich(rotor(axis, angle), up(x))), expected, atol=1e-10)


def test_rotor_quarter_turn_about_z_takes_x_to_y():
    np.testing.assert_allclose(down(sandwich(rotor([0, 0, 2], np.pi / 2), up([1, 0, 0]))),
                               [0, 1, 0], atol=1e-15)


@given(points, unit_vectors, angles, points)
def test_motor_about_line_rotates_about_that_line(p, axis, angle, x):
    expected = p + axis_angle_matrix(axis, angle) @ (x - p)
    L = line_through(p, p + 2.0 * axis)
    np.testing.assert_allclose(down(sandwich(motor(L, angle), up(x))), expected, atol=1e-9)
    M = translator(p) * rotor(axis, angle) * ~translator(p)
    np.testing.assert_allclose(M.values, motor(L, angle).values, atol=1e-10)


@given(unit_vectors, st.floats(-5, 5, width=64), points)
def test_reflection_is_householder(normal, distance, x):
    expected = x - 2 * (x @ normal - distance) * normal
    reflected = reflect(plane(normal, distance), up(x))
    np.testing.assert_allclose(down(reflected), expected, atol=1e-9)
    assert np.isclose(reflected.values[5] - reflected.values[4], 1.0)


@given(motors(), motors(), points)
def test_to_matrix_is_a_homomorphism(A, B, x):
    TA, TB = to_matrix(A), to_matrix(B)
    np.testing.assert_allclose(to_matrix(A * B), TA @ TB, atol=1e-9)
    np.testing.assert_allclose(apply(TA, x), down(sandwich(A, up(x))), atol=1e-9)
    np.testing.assert_allclose(TA[:3, :3] @ TA[:3, :3].T, np.eye(3), atol=1e-10)


@given(st.integers(0, 2**32 - 1), points)
def test_from_matrix_round_trip(seed, t):
    T = np.eye(4)
    T[:3, :3] = random_rotation(np.random.default_rng(seed))
    T[:3, 3] = t
    M = from_matrix(T)
    np.testing.assert_allclose(to_matrix(M), T, atol=1e-10)
    np.testing.assert_allclose((M * ~M).values, Multivector.scalar(1).values, atol=1e-10)


def test_from_matrix_near_half_turns():
    # Trace -1: the quaternion's scalar part is zero; Shepperd's method must pivot.
    for axis in np.eye(3):
        T = np.eye(4)
        T[:3, :3] = axis_angle_matrix(axis, np.pi - 1e-9)
        np.testing.assert_allclose(to_matrix(from_matrix(T)), T, atol=1e-12)


def test_from_matrix_rejects_non_rigid():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4, 4\)"):
        from_matrix(np.eye(3))
    with pytest.raises(ValueError, match="not orthonormal"):
        from_matrix(np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="reflection"):
        from_matrix(np.diag([-1.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="bottom row"):
        T = np.eye(4)
        T[3, 0] = 1
        from_matrix(T)
    T = np.stack([np.eye(4), np.eye(4)])
    T[1, 0, 0] = np.nan
    with pytest.raises(ValueError, match="at batch index 1: T has non-finite"):
        from_matrix(T)


def assert_same_motor(A, B, atol):
    """A and B are equal up to the sign of the double cover."""
    sign = 1.0 if np.dot(A.values, B.values) >= 0 else -1.0
    np.testing.assert_allclose(A.values, sign * B.values, atol=atol)


@given(motors())
def test_exp_of_log_is_the_motor(M):
    assert_same_motor(motor_exp(motor_log(M)), M, atol=1e-9)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-6, 1e-3, 0.5, np.pi - 1e-6, np.pi,
                                   np.pi + 1e-6, 2 * np.pi - 1e-9])
@pytest.mark.parametrize("offset", [[0, 0, 0], [0.3, -2.0, 1.0]])
def test_exp_log_at_special_angles(angle, offset):
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    M = motor(line(offset, axis), angle) * translator(0.7 * axis)
    assert_same_motor(motor_exp(motor_log(M)), M, atol=1e-12)
    x = np.array([0.1, 0.2, 0.3])
    expected = offset + axis_angle_matrix(axis, angle) @ (x - offset) + 0.7 * axis
    np.testing.assert_allclose(transform_points(motor_exp(motor_log(M)), x), expected,
                               atol=1e-12)


@given(points)
def test_log_of_pure_translation(t):
    B = motor_log(translator(t))
    np.testing.assert_allclose(B.values[[6, 7, 10]], 0, atol=1e-15)
    np.testing.assert_allclose(B.values[[8, 11, 13]], -0.5 * t, atol=1e-12)


@given(unit_vectors, st.floats(0, np.pi, width=64), points)
def test_exp_matches_rotor_and_translator(axis, angle, t):
    assert_same_motor(motor_exp(bivector(0.5 * angle * axis, [0, 0, 0])), rotor(axis, angle),
                      atol=1e-12)
    assert_same_motor(motor_exp(bivector([0, 0, 0], -0.5 * t)), translator(t), atol=1e-12)


@given(unit_vectors, st.floats(0, 3.0, width=64), points)
def test_twist_motor_is_the_matrix_exponential_of_the_twist(axis, angle, v):
    from scipy.linalg import expm

    omega = angle * axis
    twist = np.zeros((4, 4))
    twist[:3, :3] = [[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]],
                     [-omega[1], omega[0], 0]]
    twist[:3, 3] = v
    np.testing.assert_allclose(to_matrix(twist_motor(np.r_[omega, v])), expm(twist),
                               atol=1e-9)


def test_twist_motor_rejects_bad_twists():
    with pytest.raises(ValueError, match=r"twist must be finite with shape \(\.\.\., 6\)"):
        twist_motor(np.zeros(5))


def test_exp_rejects_non_motor_bivectors():
    with pytest.raises(ValueError, match="blades outside those of a motor bivector"):
        motor_exp(Multivector.from_blades({"e45": 1.0}))
    with pytest.raises(ValueError, match="e_i4 and e_i5 parts that differ"):
        motor_exp(Multivector.from_blades({"e14": 1.0}))


def test_normalize_restores_unit_after_long_chain():
    rng = np.random.default_rng(3)
    M = translator([0.0, 0.0, 0.0])
    for _ in range(500):
        step = motor(line(rng.standard_normal(3), rng.standard_normal(3)), rng.uniform(-3, 3))
        # Round each factor to single precision, as a float32 controller would.
        M = M * Motor(step.values.astype(np.float32).astype(float))
    drift = np.max(np.abs((M * ~M).values - Multivector.scalar(1).values))
    N = normalize_motor(M)
    residual = np.max(np.abs((N * ~N).values - Multivector.scalar(1).values))
    assert drift > 1e-7
    assert residual < 1e-12
    x = rng.standard_normal((10, 3))
    np.testing.assert_allclose(transform_points(N, x), transform_points(M, x), atol=1e-5)


@given(motors(), st.integers(0, 2**32 - 1))
def test_transform_points_equals_sandwich(M, seed):
    x = np.random.default_rng(seed).uniform(-3, 3, (7, 3))
    expected = down(sandwich(M, up(x)))
    np.testing.assert_allclose(transform_points(M, x), expected, atol=1e-9)


def test_transform_points_batched_motors():
    rng = np.random.default_rng(4)
    axes = rng.standard_normal((5, 3))
    M = rotor(axes, rng.uniform(0, 6, 5)) * translator(rng.standard_normal((5, 3)))
    x = rng.standard_normal((5, 3))
    out = transform_points(M, x)
    for i in range(5):
        np.testing.assert_allclose(out[i], transform_points(M[i], x[i]), atol=1e-12)


def test_chain_composes_in_eq_20_order():
    M1, M2 = rotor([0, 0, 1], np.pi / 2), translator([1, 0, 0])
    # M1 M2 X M~2 M~1: translate first, then rotate.
    np.testing.assert_allclose(down(sandwich(chain(M1, M2), up([0, 0, 0]))), [0, 1, 0],
                               atol=1e-15)
    with pytest.raises(ValueError, match="at least one motor"):
        chain()
    with pytest.raises(ValueError, match=r"motors\[1\] is not a motor"):
        chain(M1, e1)


def test_as_motor_names_the_problem():
    with pytest.raises(ValueError, match="blades outside those of a motor"):
        as_motor(Multivector.from_blades({"1": 1.0, "e1": 1.0}))
    with pytest.raises(ValueError, match="e_i4 and e_i5 parts that differ"):
        as_motor(Multivector.from_blades({"1": 1.0, "e14": 1.0}))
    with pytest.raises(ValueError, match="rotor part of zero norm"):
        as_motor(Multivector.from_blades({"e14": 1.0, "e15": 1.0}))


def test_rotor_rejects_bad_input():
    with pytest.raises(ValueError, match="zero length"):
        rotor([0, 0, 0], 1.0)
    with pytest.raises(ValueError, match="angle has a non-finite entry"):
        rotor([0, 0, 1], np.nan)


@pytest.mark.parametrize("scale", [1e2, 1e4, 1e6])
@pytest.mark.parametrize("angle", [1e-12, 0.5, np.pi])
def test_large_translations_keep_relative_precision(scale, angle):
    rng = np.random.default_rng(int(scale) + int(1000 * angle))
    p, t = scale * rng.standard_normal((2, 3))
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    M = motor(line(p, axis), angle) * translator(t)
    x = rng.standard_normal(3)
    expected = p + axis_angle_matrix(axis, angle) @ (x + t - p)
    for candidate in (M, normalize_motor(M), motor_exp(motor_log(M))):
        np.testing.assert_allclose(transform_points(candidate, x), expected, rtol=0,
                                   atol=1e-14 * scale)


@given(motors(), motors())
def test_motor_product_equals_dense_product(A, B):
    np.testing.assert_allclose((A * B).values, (Multivector(A.values) * B).values, atol=1e-9)


def test_batched_motors_of_shape_2_by_3():
    rng = np.random.default_rng(7)
    M = rotor(rng.standard_normal((2, 3, 3)), rng.uniform(0, 6, (2, 3))) * translator(
        rng.standard_normal((2, 1, 3)))
    assert M.shape == (2, 3)
    x = rng.standard_normal((2, 3, 3))
    moved = transform_points(M, x)
    T = to_matrix(M)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(moved[i, j], apply(T[i, j], x[i, j]), atol=1e-12)
            np.testing.assert_allclose(moved[i, j], down(sandwich(M[i, j], up(x[i, j]))),
                                       atol=1e-12)
    assert isinstance(M[1, 2], Motor)


def test_motor_rejects_what_is_not_a_unit_line():
    from drake_grasp.cga import Line, einf, intersect_planes

    doubled = Line((up([0, 0, 0]) ^ up([0, 0, 2]) ^ einf).dual().values)
    with pytest.raises(ValueError, match="unit direction"):
        motor(doubled, 1.0)
    parallel, ok = intersect_planes(plane([0, 0, 1], 0.0), plane([0, 0, 1], 1.0))
    assert not ok
    with pytest.raises(ValueError, match="non-finite"):
        motor(parallel, 1.0)
    with pytest.raises(ValueError, match="blades outside those of a line"):
        motor(e1, 1.0)


def test_as_motor_rejects_non_rigid_and_accepts_scaled():
    from drake_grasp.cga import basis_blade

    bad = 1 + 0.5 * basis_blade("e1234") + 0.5 * basis_blade("e1235")
    with pytest.raises(ValueError, match="not rigid"):
        as_motor(bad)
    scaled = as_motor(Multivector(2 * translator([1, 0, 0]).values))
    np.testing.assert_allclose(transform_points(scaled, [0, 0, 0]), [1, 0, 0])
    np.testing.assert_allclose((normalize_motor(scaled) * ~normalize_motor(scaled)).values,
                               Multivector.scalar(1).values, atol=1e-15)
