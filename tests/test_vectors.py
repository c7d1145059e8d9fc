"""vectors.cross against numpy's, on the shapes the callers use (broadcast included)."""

import numpy as np
import pytest

from drake_grasp.vectors import cross


@pytest.mark.parametrize("a_shape, b_shape", [((3,), (3,)), ((7, 3), (7, 3)), ((3,), (7, 3)),
                                              ((9, 1, 3), (4, 3)), ((2, 5, 3), (3,))])
def test_cross_is_numpys(a_shape, b_shape):
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal(a_shape), rng.standard_normal(b_shape)
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), rtol=0, atol=1e-15)
