"""The dense core against kingdon's Algebra(4, 1), plus its own invariants."""

import numpy as np
import pytest
from hypothesis import given

from drake_grasp.cga import E, I_c, I_e, Multivector, e1, e2, e3, e4, e5, einf, eo
from drake_grasp.cga.kernels import BLADES

from .strategies import ORACLE, from_oracle, multivectors, to_oracle


def close(actual, expected, rtol=1e-10):
    scale = max(1.0, np.max(np.abs(expected)))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale)


def test_blade_order():
    assert Multivector.BLADES[:6] == ("1", "e1", "e2", "e3", "e4", "e5")
    assert Multivector.BLADES[6:16] == ("e12", "e13", "e14", "e15", "e23", "e24", "e25",
                                        "e34", "e35", "e45")
    assert Multivector.BLADES[-1] == "e12345"
    assert len(set(BLADES)) == 32


def test_metric_and_null_basis():
    for v, square in ((e1, 1), (e2, 1), (e3, 1), (e4, 1), (e5, -1)):
        close((v * v).values, Multivector.scalar(square).values)
    close((einf * einf).values, np.zeros(32))
    close((eo * eo).values, np.zeros(32))
    assert (einf | eo).scalar_part == -1.0
    close(E.values, (einf ^ eo).values)
    close(I_c.values, (I_e * E).values)


@given(multivectors, multivectors)
def test_geometric_product_matches_kingdon(a, b):
    close((a * b).values, from_oracle(to_oracle(a).gp(to_oracle(b))))


@given(multivectors, multivectors)
def test_outer_product_matches_kingdon(a, b):
    close((a ^ b).values, from_oracle(to_oracle(a).op(to_oracle(b))))


@given(multivectors, multivectors)
def test_left_contraction_matches_kingdon(a, b):
    close((a | b).values, from_oracle(to_oracle(a).lc(to_oracle(b))))


@given(multivectors)
def test_reverse_and_dual_match_kingdon(a):
    close((~a).values, from_oracle(to_oracle(a).reverse()))
    # Our dual is A I_c (the paper's); kingdon's dual() is A I_c^-1 = our undual.
    close(a.dual().values, from_oracle(to_oracle(a).gp(ORACLE.pseudoscalar([1.0]))))
    close(a.undual().values, from_oracle(to_oracle(a).dual()))
    close(a.dual().undual().values, a.values)


@given(multivectors, multivectors, multivectors)
def test_associative_and_distributive(a, b, c):
    close(((a * b) * c).values, (a * (b * c)).values, rtol=1e-9)
    close((a * (b + c)).values, (a * b + a * c).values)
    close(((a ^ b) ^ c).values, (a ^ (b ^ c)).values, rtol=1e-9)


def test_batched_products_broadcast():
    rng = np.random.default_rng(1)
    a = Multivector(rng.standard_normal((4, 1, 32)))
    b = Multivector(rng.standard_normal((3, 32)))
    product = a * b
    assert product.shape == (4, 3)
    close(product[2, 1].values, (a[2, 0] * b[1]).values)
    big = Multivector(rng.standard_normal((5000, 32)))
    close((big * b[0]).values[4321], (big[4321] * b[0]).values)


def test_scalars_and_arrays_as_factors():
    a = e1 + 2 * (e1 * e2)
    close((a * 3).values, (3 * a).values)
    close((a / 2).values, (0.5 * a).values)
    close((np.float64(2) * a).values, (a + a).values)
    batch = Multivector(np.ones((3, 32))) * np.array([1.0, 2.0, 3.0])
    close(batch.values[:, 5], [1.0, 2.0, 3.0])
    close((a + 1).values, (a + Multivector.scalar(1)).values)
    close((1 - a).values, (Multivector.scalar(1) - a).values)


def test_grade_selection():
    a = 1 + e1 + (e1 ^ e2) + I_c
    close(a.grade(0).values, Multivector.scalar(1).values)
    close(a.grade((1, 5)).values, (e1 + I_c).values)
    with pytest.raises(ValueError, match="grades run from 0 to 5"):
        a.grade(6)


def test_blade_access_and_printing():
    a = Multivector.from_blades({"1": 2.0, "e12": -1.5})
    assert a["e12"] == -1.5
    assert str(a) == "2 - 1.5 e12"
    assert "shape=(2,)" in repr(Multivector(np.zeros((2, 32))))
    with pytest.raises(ValueError, match="unknown blade 'e21'"):
        a["e21"]


@given(multivectors)
def test_norm_of_versors_and_normalized(a):
    v = a.grade(1)
    if abs(v.norm_squared()) > 1e-6:
        unit = v.normalized()
        assert np.isclose(abs((unit * unit).scalar_part), 1.0)


def test_normalized_rejects_null():
    with pytest.raises(ValueError, match="null multivector"):
        einf.normalized()


@given(multivectors)
def test_inverse_of_versors_and_general_values(a):
    versor = (e1 + 0.3 * e2 + 0.1 * e5) * (e3 + 2 * e4)
    close((versor * versor.inverse()).values, Multivector.scalar(1).values)
    matrix_condition = np.linalg.cond(
        np.array([(a * Multivector(np.eye(32)[j])).values for j in range(32)]).T)
    if matrix_condition < 1e8:
        close((a * a.inverse()).values, Multivector.scalar(1).values, rtol=1e-6)


def test_inverse_rejects_non_invertible():
    with pytest.raises(ValueError, match="not invertible"):
        (1 + e1).inverse()
    with pytest.raises(ValueError, match="not invertible at batch index 1"):
        Multivector(np.stack([e1.values, einf.values])).inverse()


def test_bad_values_and_operands():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 32\)"):
        Multivector(np.zeros(31))
    with pytest.raises(TypeError, match="cannot combine a Multivector with str"):
        e1 * "x"
    with pytest.raises(TypeError, match="ambiguous"):
        e1 / e2


def test_inverse_of_a_batch_of_non_versors():
    A = 1 + 0.5 * (e1 * e2) + e3
    batch = Multivector(np.stack([A.values, (2 + e1).values]))
    inverse = batch.inverse()
    for i in range(2):
        close((batch[i] * inverse[i]).values, Multivector.scalar(1).values, rtol=1e-12)


def test_inverse_of_a_far_translator():
    from drake_grasp.cga import translator

    T = translator([1e7, 0, 0])
    close((T * T.inverse()).values, Multivector.scalar(1).values)


def test_indexing_keeps_the_type_and_accessors_copy():
    from drake_grasp.cga import Line, line_through, plane

    lines = line_through([0, 0, 0], [[1, 0, 0], [0, 1, 0]])
    assert isinstance(lines[1], Line)
    np.testing.assert_allclose(lines[1].direction, [0, 1, 0])
    p = plane([0, 0, 1], 1.0)
    p.normal[0] = 5.0
    np.testing.assert_allclose(p.normal, [0, 0, 1])
