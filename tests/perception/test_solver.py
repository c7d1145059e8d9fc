"""The Gauss-Newton steps' compiled pieces (:mod:`drake_grasp.perception.estimation.
solver` and :mod:`~drake_grasp.perception.estimation.residuals`) against their
definitions in numpy: the Huber cost, its reweighted normal equations, and the hold of
the turns a symmetry leaves unseen."""

import numpy as np
import pytest

from drake_grasp.cga import from_matrix
from drake_grasp.objects import make_object
from drake_grasp.perception import EstimatorConfig, PoseEstimator, StereoRigParams
from drake_grasp.perception.estimation.residuals import huber, huber_sum, normal_equations
from drake_grasp.perception.estimation.solver import stiffened, unit_twists

RIG = StereoRigParams()


def numpy_huber(r, delta):
    a = np.abs(r)
    return np.where(a <= delta, 0.5 * r * r, delta * (a - 0.5 * delta))


def test_the_huber_cost_is_its_definition():
    """Quadratic up to delta and linear beyond, continuous at delta; zero for none."""
    r = np.random.default_rng(0).normal(scale=3.0, size=500)
    r[:3] = [0.0, 1.5, -1.5]
    assert huber_sum(r, 1.5) == pytest.approx(float(np.sum(numpy_huber(r, 1.5))), rel=1e-13)
    assert huber(1.5, 1.5) == pytest.approx(0.5 * 1.5**2)
    assert huber(-4.0, 1.0) == pytest.approx(3.5)
    assert huber_sum(np.zeros(0), 1.0) == 0.0


@pytest.mark.parametrize("columns", [6, 8])
def test_the_normal_equations_are_the_reweighted_least_squares_system(columns):
    """H = Jᵀ W J and g = Jᵀ W r with the Huber weights (1 up to delta, delta / |r|
    beyond, a zero residual weighted 1 even for delta 0), for the pose alone and with
    two bias columns; H symmetric to the bit; a NaN or infinite residual spreads NaN
    where numpy's products do; no rows give zeros of the unknowns' size."""
    rng = np.random.default_rng(columns)
    J = rng.normal(size=(300, columns)) * rng.uniform(1, 1e3, size=columns)
    r = rng.normal(scale=2.0, size=300)
    r[:5] = [0.0, 1.0, -1.0, 50.0, -1e-14]
    H, g = normal_equations(J, r, 1.0)
    a = np.abs(r)
    w = np.where(a <= 1.0, 1.0, 1.0 / np.maximum(a, 1e-12))
    np.testing.assert_allclose(H, J.T @ (J * w[:, None]), rtol=1e-12)
    np.testing.assert_allclose(g, (J * w[:, None]).T @ r, rtol=1e-12, atol=1e-9)
    assert np.array_equal(H, H.T)
    H0, g0 = normal_equations(J, np.zeros(300), 0.0)      # |r| <= delta: weight 1
    np.testing.assert_allclose(H0, J.T @ J, rtol=1e-12)
    assert not g0.any()
    bad = r.copy()
    bad[5:7] = [np.nan, np.inf]                            # as numpy: NaN spreads
    Hb, gb = normal_equations(J, bad, 1.0)
    a = np.abs(bad)
    with np.errstate(invalid="ignore"):
        JW = J * np.where(a <= 1.0, 1.0, 1.0 / np.maximum(a, 1e-12))[:, None]
        np.testing.assert_array_equal(np.isnan(Hb), np.isnan(J.T @ JW))
        np.testing.assert_array_equal(np.isnan(gb), np.isnan(JW.T @ bad))
    empty = normal_equations(np.zeros((0, columns)), np.zeros(0), 1.0)
    assert np.array_equal(empty[0], np.zeros((columns, columns)))
    assert np.array_equal(empty[1], np.zeros(columns))


@pytest.fixture(scope="module")
def solvers():
    """Each symmetry's solver: axial (cylinder), spherical (sphere), discrete (box)."""
    return {kind: PoseEstimator(make_object(kind), RIG, EstimatorConfig()).solver
            for kind in ("cylinder", "sphere", "box")}


def numpy_hold(H, twists):
    for twist in twists:
        H = H + np.trace(H) * np.outer(twist, twist)
    return H


def test_the_unseen_turns_are_unit_turns_about_the_symmetry_centre(solvers):
    """A cylinder's one twist is its axis in the rig frame, a sphere's three are any
    three axes: unit twists (ω, v) that leave the symmetry centre still (v + ω × c = 0);
    a box has none."""
    rng = np.random.default_rng(1)
    T = np.eye(4)
    T[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0] * [1, 1, -1]
    if np.linalg.det(T[:3, :3]) < 0:
        T[:3, :3] *= -1
    T[:3, 3] = [0.05, -0.02, 0.6]
    M = from_matrix(T)
    for kind, count in (("cylinder", 1), ("sphere", 3), ("box", 0)):
        solver = solvers[kind]
        twists = solver.symmetry_twists(M)
        assert twists.shape == (count, 6)
        centre = T[:3, :3] @ solver.symmetry.center + T[:3, 3]
        for twist in twists:
            assert np.linalg.norm(twist) == pytest.approx(1.0, abs=1e-14)
            np.testing.assert_allclose(twist[3:] + np.cross(twist[:3], centre), 0.0,
                                       atol=1e-15)
        if kind == "cylinder":
            axis = T[:3, :3] @ solver.symmetry.axis
            np.testing.assert_allclose(np.cross(twists[0][:3], axis), 0.0, atol=1e-15)


def test_the_hold_is_the_trace_along_each_unseen_turn(solvers):
    """H plus its trace (the sum's so far) times t tᵀ for each unseen twist, as the
    numpy loop computes it; H itself, unchanged, for a discrete symmetry. Along a
    cylinder's one held turn t, tᵀ H t grows by the trace, and a step's part along it
    shrinks."""
    rng = np.random.default_rng(2)
    A = rng.normal(size=(40, 6))
    H = A.T @ A
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.1, 0.7]
    M = from_matrix(T)
    for kind in ("cylinder", "sphere"):
        solver = solvers[kind]
        twists = solver.symmetry_twists(M)
        held = solver.hold_unseen(H, M)
        np.testing.assert_allclose(held, numpy_hold(H, twists), rtol=1e-14)
        assert not np.shares_memory(held, H)
        if kind == "cylinder":
            t = twists[0]
            assert t @ held @ t == pytest.approx(t @ H @ t + np.trace(H), rel=1e-13)
            g = rng.normal(size=6)
            free, stiff = np.linalg.solve(H, g), np.linalg.solve(held, g)
            assert abs(t @ stiff) < 0.5 * abs(t @ free)
    assert solvers["box"].hold_unseen(H, M) is H
    wide = np.zeros((8, 8))                      # the lines' pose block, with bias columns
    wide[:6, :6] = H
    twists = solvers["cylinder"].symmetry_twists(M)
    held = solvers["cylinder"].hold_unseen(wide[:6, :6], M)
    np.testing.assert_allclose(held, numpy_hold(H, twists), rtol=1e-14)
    assert np.array_equal(held, held.T)


def test_the_kernels_refuse_shapes_they_would_read_past():
    """The compiled loops index without bounds checks, so they check their shapes: rows
    and residuals of different lengths, a matrix not 6x6, axes not of three coordinates."""
    with pytest.raises(ValueError, match="as many rows"):
        normal_equations(np.zeros((5, 6)), np.zeros(4), 1.0)
    with pytest.raises(ValueError, match="must be 6x6"):
        stiffened(np.eye(5), np.zeros((1, 6)))
    with pytest.raises(ValueError, match="must be 6x6"):
        stiffened(np.eye(6), np.zeros((1, 5)))
    with pytest.raises(ValueError, match=r"axes must be \(k, 3\)"):
        unit_twists(np.zeros((1, 2)), np.zeros(3))
    with pytest.raises(ValueError, match=r"axes must be \(k, 3\)"):
        unit_twists(np.eye(3), np.zeros(2))
