"""The closed forms on one motor (drake_grasp.cga.single), which the versors take for a
single Motor, against the dense geometric product, kingdon, and the batched path (the
same motor as a batch of one)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from drake_grasp.cga import (Motor, Multivector, from_matrix, motor_exp, motor_log,
                             normalize_motor, sandwich, to_matrix, twist_motor, up)

from .strategies import motors, points, to_oracle


def batch(M):
    """The same multivector as a batch of one, which takes the numpy path."""
    return type(M)(M.values[None])


scales = st.floats(0.2, 5.0, width=64)


@given(motors(), motors(), scales)
def test_the_product_is_the_dense_product_and_kingdons(A, B, scale):
    A = Motor(scale * A.values)
    single = (A * B).values
    np.testing.assert_allclose(single, (Multivector(A.values) * B).values, atol=1e-9)
    oracle = to_oracle(A) * to_oracle(B)
    np.testing.assert_allclose(single, (batch(A) * batch(B)).values[0], atol=1e-12)
    np.testing.assert_allclose(
        single[[0, 6, 7, 10, 8, 9]],
        [oracle.e, oracle.e12, oracle.e13, oracle.e23, oracle.e14, oracle.e15], atol=1e-9)


@given(motors(), points, scales)
def test_a_motor_on_a_point_is_the_sandwich_and_kingdons(M, x, scale):
    M = Motor(scale * M.values)
    X = up(x)
    single = sandwich(M, X)
    assert type(single) is type(X)
    np.testing.assert_allclose(single.values, sandwich(batch(M), batch(X)).values[0],
                               atol=1e-9 * scale ** 2 * (1 + x @ x))
    oracle = to_oracle(M) * to_oracle(X) * ~to_oracle(M)
    np.testing.assert_allclose(single.values[1:6], [oracle.e1, oracle.e2, oracle.e3,
                                                    oracle.e4, oracle.e5],
                               atol=1e-9 * scale ** 2 * (1 + x @ x))


def test_a_motor_that_is_not_rigid_takes_the_general_path():
    M = motor_exp(Multivector.from_blades({"e12": 0.3, "e14": 0.2, "e15": 0.2}))
    values = M.values.copy()
    values[[26, 27]] += 0.05                            # an e123∧e∞ part of M M̃
    X = up(np.array([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(sandwich(Motor(values), X).values,
                               sandwich(batch(Motor(values)), batch(X)).values[0], atol=1e-12)


def test_a_motor_on_more_than_a_vector_takes_the_general_path():
    M = motor_exp(Multivector.from_blades({"e12": 0.3, "e14": 0.2, "e15": 0.2}))
    X = Multivector.from_blades({"e1": 1.0, "e23": 2.0})
    np.testing.assert_allclose(sandwich(M, X).values, sandwich(batch(M), batch(X)).values[0],
                               atol=1e-12)


@given(motors(), scales)
def test_log_exp_and_normalize_are_the_batched_ones(M, scale):
    M = Motor(scale * M.values)
    np.testing.assert_allclose(normalize_motor(M).values, normalize_motor(batch(M)).values[0],
                               atol=1e-12)
    B = motor_log(M)
    np.testing.assert_allclose(B.values, motor_log(batch(M)).values[0], atol=1e-9)
    np.testing.assert_allclose(motor_exp(B).values, motor_exp(batch(B)).values[0], atol=1e-12)


@pytest.mark.parametrize("blades, message", [
    ({"e45": 1.0}, "blades outside those of a motor bivector"),
    ({"e14": 1.0}, "e_i4 and e_i5 parts that differ"),
    ({"e12": np.nan}, "non-finite coefficients"),
    ({"e12": 1.0, "e123": 1e-6}, "blades outside those of a motor bivector"),
])
def test_exp_of_one_bad_bivector_says_why(blades, message):
    with pytest.raises(ValueError, match=message):
        motor_exp(Multivector.from_blades(blades))


@given(motors(), points)
def test_a_twists_motor_and_a_transforms_motor_are_the_batched_ones(M, twist_half):
    """twist_motor, to_matrix and from_matrix of one twist, motor or transform take the
    closed forms (to_matrix removing the motor's scale):
    equal to a batch of one (whose numpy path tests/cga/test_versors checks against
    the matrix exponential and to_matrix), and from_matrix inverts to_matrix."""
    twist = np.concatenate([0.3 * twist_half, twist_half[::-1]])
    np.testing.assert_allclose(twist_motor(twist).values, twist_motor(twist[None]).values[0],
                               atol=1e-12)
    T = to_matrix(normalize_motor(M))
    np.testing.assert_allclose(T, to_matrix(batch(normalize_motor(M)))[0], atol=1e-12)
    np.testing.assert_allclose(to_matrix(Motor(3.0 * M.values)), to_matrix(batch(M))[0],
                               atol=1e-12)
    single = from_matrix(T)
    np.testing.assert_allclose(single.values, from_matrix(T[None]).values[0], atol=1e-12)
    np.testing.assert_allclose(to_matrix(single), T, atol=1e-12)


def test_a_transform_that_is_not_rigid_is_refused_by_name():
    """One transform that fails a check takes the batched path, which names it."""
    sheared = np.eye(4)
    sheared[0, 1] = 0.1
    with pytest.raises(ValueError, match="not orthonormal"):
        from_matrix(sheared)
    flipped = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="reflection"):
        from_matrix(flipped)
    with pytest.raises(ValueError, match="non-finite"):
        from_matrix(np.full((4, 4), np.nan))
