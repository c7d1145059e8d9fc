"""The point embedding of eq. (5) and its inverse."""

import numpy as np
import pytest
from hypothesis import given

from drake_grasp.cga import Multivector, Point, down, einf, plane, sandwich, sphere, up

from .strategies import motors, points


@given(points, points)
def test_inner_product_is_minus_half_squared_distance(x, y):
    X, Y = up(x), up(y)
    assert np.isclose((X | Y).scalar_part, -0.5 * np.sum((x - y) ** 2), atol=1e-10)
    assert np.isclose((X | einf).scalar_part, -1.0)
    assert np.isclose((X | X).scalar_part, 0.0, atol=1e-10)


@given(points)
def test_down_inverts_up_for_any_weight(x):
    np.testing.assert_allclose(down(up(x)), x, atol=1e-12)
    np.testing.assert_allclose(down(-3.5 * up(x)), x, atol=1e-12)
    assert isinstance(up(x), Point)
    np.testing.assert_allclose(up(x).position, x, atol=1e-12)


@given(motors(), points)
def test_motors_keep_points_null_and_normalised(M, x):
    X = sandwich(M, up(x))
    assert isinstance(X, Point)
    assert abs((X | X).scalar_part) < 1e-8 * (1 + np.sum(x * x))
    assert np.isclose((X | einf).scalar_part, -1.0)
    assert np.allclose(X.grade((0, 2, 3, 4, 5)).values, 0, atol=1e-10)


def test_batched_up_down():
    x = np.random.default_rng(2).standard_normal((4, 5, 3))
    X = up(x)
    assert X.shape == (4, 5)
    np.testing.assert_allclose(down(X), x, atol=1e-12)


@pytest.mark.parametrize("bad", [[np.nan, 0, 0], [0, np.inf, 0]])
def test_up_rejects_non_finite(bad):
    with pytest.raises(ValueError, match="non-finite entry"):
        up(bad)


def test_up_rejects_wrong_shape():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3\); got \(2,\)"):
        up([1.0, 2.0])


def test_down_rejects_what_is_not_a_finite_point():
    with pytest.raises(ValueError, match="weight -X·e∞ is zero"):
        down(einf)
    with pytest.raises(ValueError, match="weight -X·e∞ is zero"):
        down(plane([0, 0, 1], 2.0))
    with pytest.raises(ValueError, match="not null"):
        down(sphere([1, 2, 3], 0.5))
    with pytest.raises(ValueError, match="not a vector"):
        down(up([1, 2, 3]) + Multivector.from_blades({"e12": 1.0}))
    with pytest.raises(ValueError, match="non-finite"):
        down(Multivector(np.full(32, np.nan)))
    batch = Multivector(np.stack([up([1, 2, 3]).values, einf.values]))
    with pytest.raises(ValueError, match="at batch index 1"):
        down(batch)
    with pytest.raises(TypeError, match="takes a Multivector"):
        down(np.zeros(32))


def test_far_points_and_small_spheres():
    np.testing.assert_allclose(down(up([1.5e4, 0, 0])), [1.5e4, 0, 0])
    np.testing.assert_allclose(down(up([1e6, 2.0, 3.0])), [1e6, 2.0, 3.0], rtol=1e-15)
    with pytest.raises(ValueError, match="not null"):
        down(sphere([500, 0, 0], 0.01))
