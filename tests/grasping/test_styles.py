"""The three grasp styles (eqs. 43-51) and their quality."""

import numpy as np
import pytest

from drake_grasp.cga import Multivector
from drake_grasp.grasping import (grasp_quality, hand_reach, object_model, plan_grasps,
                                  refine_style1)
from drake_grasp.grasping.planner import support_plane
from drake_grasp.grasping.styles import (HALF_SPACING, PAIR_SPACING, RING_FRICTION_SHARE,
                                     reflect_normal, rings)
from drake_grasp.hand import BarrettParams
from drake_grasp.objects import make_object


def test_cylinder_style_1_is_one_cross_section_at_120_degrees():
    obj = make_object("cylinder")
    plan = plan_grasps(obj, styles=(1,))
    assert plan and not plan.reasons
    size = obj.size
    for grasp in plan:
        z = grasp.contacts[:, 2]
        assert np.ptp(z) < 1e-6 * size                              # one cross-section
        angles = np.degrees(np.arccos(np.clip(grasp.normals @ grasp.normals.T, -1, 1)))
        np.testing.assert_allclose(angles[np.triu_indices(3, 1)], 120.0, atol=1e-4)
        assert np.linalg.norm(grasp.normals.sum(0)) <= 1e-6          # eq. (43)
        moment = np.cross(grasp.contacts, grasp.normals).sum(0)      # eq. (44), H ∧ N
        assert np.linalg.norm(moment) / size <= 1e-6
        assert grasp.quality.force_closure


def test_sphere_style_1_exists_for_every_orientation_of_the_triangle():
    obj = make_object("sphere", radius=0.04)
    model = object_model(obj)
    rng = np.random.default_rng(21)
    for _ in range(12):
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        first = np.cross(axis, rng.standard_normal(3))
        first /= np.linalg.norm(first)
        second = np.cross(axis, first)
        directions = [np.cos(a) * first + np.sin(a) * second
                      for a in 2 * np.pi / 3 * np.arange(3) + 0.1 * rng.standard_normal(3)]
        # Initial (s, t) of the perturbed triangle's corners.
        params = [[np.arccos(-d[2]) / np.pi, (np.arctan2(d[1], d[0]) / (2 * np.pi)) % 1.0]
                  for d in directions]
        found = refine_style1(model, np.array(params), friction=0.5)
        assert found, f"no style-1 grasp for the triangle normal to {axis}"
        grasp = found[0]
        assert np.linalg.norm(grasp.normals.sum(0)) < 1e-6
        plane_normal = np.cross(*(grasp.contacts[1:] - grasp.contacts[0]))
        plane_normal /= np.linalg.norm(plane_normal)
        assert abs(plane_normal @ grasp.contacts[0]) < 1e-6           # a great circle
        # ... near the requested one (the refinement moves the perturbed corners).
        assert abs(plane_normal @ axis) > np.cos(np.radians(15))


def support_minimum(wrenches, directions):
    """min over unit directions u of max_i u·w_i: the distance from the origin to the
    boundary of conv(w), from above (an oracle independent of the hull's facets):
    sampled directions, the best refined by Nelder-Mead on the unit sphere."""
    from scipy.optimize import minimize

    def support(u):
        return float((wrenches @ (u / np.linalg.norm(u))).max())

    values = (directions @ wrenches.T).max(axis=1)
    best = [minimize(support, directions[i], method="Nelder-Mead",
                     options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 20000}).fun
            for i in np.argsort(values)[:20]]
    return min(min(best), float(values.min()))


def test_epsilon_of_a_symmetric_sphere_grasp_against_an_independent_oracle():
    radius, friction = 0.04, 0.5
    angles = 2 * np.pi / 3 * np.arange(3)
    normals = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
    contacts = radius * normals
    quality = grasp_quality(contacts, normals, friction, np.zeros(3), radius)
    assert quality.force_closure
    # The friction pyramids built here, not with the production contact_wrenches: at each
    # contact, 8 edges -n + μ (cos φ e_z + sin φ (n × e_z)), φ = 0, 45°, ..., with the
    # moments about the centre over the torque scale (the sphere's radius).
    phi = np.radians(45.0 * np.arange(8))
    up = np.array([0.0, 0.0, 1.0])
    forces = np.array([-n + friction * (np.cos(f) * up + np.sin(f) * np.cross(n, up))
                       for n in normals for f in phi])
    arms = np.repeat(contacts, 8, axis=0)
    wrenches = np.hstack([forces, np.cross(arms, forces) / radius])
    directions = np.random.default_rng(3).standard_normal((50_000, 6))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    oracle = support_minimum(wrenches, directions)
    assert quality.epsilon <= oracle + 1e-12        # no direction has less support
    assert oracle <= 1.01 * quality.epsilon         # and the search comes close
    # By the grasp's symmetry, a pure torque about the triangle's axis has support
    # μ · (max over edges of the unit tangential moment) = μ; epsilon is no larger.
    assert quality.epsilon <= friction + 1e-12


def test_frictionless_wrench_spaces_need_enough_contacts():
    from drake_grasp.grasping.quality import contact_wrenches, wrench_space_quality

    # Two contacts on each face of a unit cube, off-centre so they resist torques:
    # 12 frictionless contacts can hold it; the six of one half cannot.
    contacts, normals = [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            for offset in (0.3, -0.3):
                n = np.zeros(3)
                n[axis] = sign
                p = 0.5 * n.copy()
                p[(axis + 1) % 3] = offset
                p[(axis + 2) % 3] = 0.2 * offset / abs(offset) * sign
                contacts.append(p)
                normals.append(n)
    contacts, normals = np.array(contacts), np.array(normals)
    held = wrench_space_quality(contact_wrenches(contacts, normals, 0.0, np.zeros(3), 1.0))
    assert held.force_closure and held.epsilon > 0
    upper = normals @ [1.0, 1.0, 1.0] > 0
    loose = wrench_space_quality(contact_wrenches(contacts[upper], normals[upper], 0.0,
                                                  np.zeros(3), 1.0))
    assert not loose.force_closure


def test_frictionless_grasps_are_never_force_closure_but_with_friction_they_are():
    for kind in ("cylinder", "sphere", "box"):
        plan = plan_grasps(make_object(kind), styles=(1,), friction=0.5)
        assert plan and all(g.quality.force_closure for g in plan)
        model = object_model(make_object(kind))
        for grasp in plan:
            frictionless = grasp_quality(grasp.contacts, grasp.normals, 0.0, model.center,
                                         model.torque_scale)
            assert not frictionless.force_closure and frictionless.epsilon == 0.0


@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_style_3_parallel_grasps(kind):
    obj = make_object(kind)
    plan = plan_grasps(obj, styles=(3,))
    assert plan, plan.reasons
    model = object_model(obj)
    for grasp in plan:
        n1, n2, n3 = grasp.normals
        np.testing.assert_allclose(n1, n2, atol=1e-6)               # eq. (51)
        np.testing.assert_allclose(n1, -n3, atol=1e-6)
        assert abs(n3 @ model.principal_axis) < 1e-6                 # orthogonal to L_p
        # In π_b = L_p · N3, the plane through the principal axis containing N3.
        pi_b_normal = np.cross(model.principal_axis, n3)
        for p in grasp.contacts:
            assert abs((p - model.center) @ pi_b_normal) < 1e-6
        p1, p2, p3 = grasp.contacts

        def across(a, b):
            d = a - b
            return np.linalg.norm(d - (d @ n3) * n3)
        assert across(p1, p2) == pytest.approx(PAIR_SPACING, abs=1e-4)
        assert across(p1, p3) == pytest.approx(HALF_SPACING, abs=1e-4)
        assert across(p2, p3) == pytest.approx(HALF_SPACING, abs=1e-4)
        # Eq. (50)'s forces balance the contacts: no net force and no net moment.
        forces = grasp.forces[:, None] * grasp.normals
        np.testing.assert_allclose(forces.sum(axis=0), 0.0, atol=1e-9)
        moments = np.cross(grasp.contacts - grasp.contacts.mean(axis=0), forces)
        np.testing.assert_allclose(moments.sum(axis=0), 0.0, atol=1e-9)


BULGE = {"bottle": 1.72e-3, "cylinder": 2.02e-3}


def cylinder_bulge(points, normal, center, axis, radius, n=300):
    """The furthest a cylinder's side stands out past the triangle of points along normal:
    from each point of a fine grid over the triangle, the ray along normal to the side."""
    u, v = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    keep = u + v <= 1
    a, b, c = points
    grid = a + u[keep, None] * (b - a) + v[keep, None] * (c - a) - center
    flat = grid - np.outer(grid @ axis, axis)            # components across the axis
    dn = normal - (normal @ axis) * axis
    # |flat + h dn| = radius, the root with h >= 0 (the grid lies inside the side).
    qa, qb, qc = dn @ dn, 2 * flat @ dn, (flat * flat).sum(axis=1) - radius**2
    return float(((-qb + np.sqrt(qb**2 - 4 * qa * qc)) / (2 * qa)).max())


@pytest.mark.parametrize("kind", ["bottle", "cylinder"])
def test_style_2_puts_normals_in_pi_b(kind):
    obj = make_object(kind)
    plan = plan_grasps(obj, styles=(2,))
    assert plan, plan.reasons
    axis = object_model(obj).principal_axis
    np.testing.assert_allclose(np.abs(axis), [0, 0, 1], atol=1e-9)
    for grasp in plan:
        assert np.abs(grasp.palm.normals @ axis).max() < 1e-3        # eq. (48)
        gaps = np.linalg.norm(grasp.palm.points[:, None] - grasp.palm.points[None], axis=-1)
        np.testing.assert_allclose(gaps[np.triu_indices(3, 1)], 0.025, atol=1e-6)
        # A flat palm on a curved side touches its bulge (docs/results.md: 1.72 mm on the
        # bottle, 2.02 mm on the cylinder), and against the exact cylindrical side the palm
        # rests on (the bottle's body is one); 2e-5 m allows for the 25 x 25 samples.
        assert grasp.palm.bulge == pytest.approx(BULGE[kind], abs=1e-5)
        exact = cylinder_bulge(grasp.palm.points, grasp.palm.normal,
                               object_model(obj).center, axis, obj.dimensions["radius"])
        assert grasp.palm.bulge == pytest.approx(exact, abs=2e-5)
        assert np.abs(grasp.normals @ axis).max() < 1e-6
        assert grasp.net_force < 1e-6 and grasp.net_moment < 1e-6
        assert grasp.palm.normal @ (grasp.palm.center - object_model(obj).center) > 0


def test_reflection_of_eq_47_is_the_geometric_product():
    rng = np.random.default_rng(8)
    n1, n3 = rng.standard_normal((2, 3))
    n1, n3 = n1 / np.linalg.norm(n1), n3 / np.linalg.norm(n3)

    def vector(v):
        values = np.zeros(32)
        values[1:4] = v
        return Multivector(values)
    product = (vector(n3) * vector(n1) * vector(n3).inverse()).values
    np.testing.assert_allclose(product[1:4], reflect_normal(n3, n1), atol=1e-15)
    assert np.abs(np.delete(product, [1, 2, 3])).max() < 1e-15


def test_a_tapered_cup_is_held_by_a_frictional_ring():
    """The cup's side normals all point down: no frictionless style-1 grasp on its side.
    A ring (three equal forces 120° apart in one cross-section) balances across the
    axis, and friction carries the rest within half its cone."""
    obj = make_object("cup")
    model = object_model(obj)
    friction = 0.5
    rings_, reason = rings(model, friction, hand_reach(BarrettParams()))
    assert len(rings_) == 1 and reason == ""
    ring = rings_[0]
    assert np.ptp(ring.contacts[:, 2]) < 1e-6 * obj.size               # one cross-section
    angles = np.degrees(np.arctan2(ring.contacts[:, 1], ring.contacts[:, 0]))
    gaps = np.sort((angles - angles[0]) % 360.0)
    np.testing.assert_allclose(gaps, [0.0, 120.0, 240.0], atol=1e-3)
    across = ring.normals.sum(0)[:2]
    assert np.linalg.norm(across) < 1e-6                                 # balanced across
    along = ring.normals[:, 2]
    tangent = np.abs(along) / np.sqrt(1 - along**2)
    assert np.all(tangent <= RING_FRICTION_SHARE * friction)
    np.testing.assert_allclose(ring.net_force, np.abs(along.mean()), rtol=1e-6)
    assert ring.quality.force_closure
    assert rings(model, 0.0, None) == ([], "without friction no ring holds")
    box = object_model(make_object("box"))
    assert rings(box, friction, None) == ([], "the object is not a solid of revolution")


def test_a_thin_disk_is_ringed_above_the_table():
    """The disk's frictionless rings sit at mid-rim, where a 9.5 mm fingertip would reach
    below the table; with the table as the support the ring rises to the rim's top."""
    obj = make_object("disk")
    hand = BarrettParams()
    free = plan_grasps(obj, styles=(1,))
    up, height = support_plane(obj)
    assert height == pytest.approx(0.0, abs=1e-12)
    assert any(g.contacts[:, 2].min() < hand.D3 for g in free)
    standing = plan_grasps(obj, styles=(1,), support=(up, height))
    assert standing
    for grasp in standing:
        centres = grasp.contacts + hand.D3 * grasp.normals
        assert centres[:, 2].min() - hand.D3 >= height                     # tips above it
        assert grasp.contacts[:, 2].min() >= hand.D3        # risen from mid-rim (5 mm)
        assert grasp.quality.force_closure
    # Style 3's grasps of the disk pinch its faces, one of them on the table: none left.
    assert 3 in plan_grasps(obj, styles=(3,), support=(up, height)).reasons


def test_a_support_must_be_a_plane():
    obj = make_object("disk")
    with pytest.raises(ValueError, match="up must be a finite, non-zero 3-vector"):
        plan_grasps(obj, styles=(1,), support=((0, 0, 0), 0.0))
    with pytest.raises(ValueError, match="height must be finite"):
        plan_grasps(obj, styles=(1,), support=((0, 0, 1), float("nan")))
    with pytest.raises(ValueError, match="up must be"):
        support_plane(obj, up=(0, 0, np.inf))


def test_plans_say_why_a_style_has_no_grasp():
    # A sphere has no two points of one normal: no exact style 3 grasp, and without
    # friction none at all; with friction its pinch closes (the lines of action alone).
    sphere = make_object("sphere")
    frictionless = plan_grasps(sphere, styles=(3,), friction=0.0)
    assert not frictionless and "parallel" in frictionless.reasons[3]
    pinch = plan_grasps(sphere, styles=(3,)).best(3)
    assert pinch is not None and pinch.quality.force_closure
    assert np.degrees(np.arccos(-pinch.normals[0] @ pinch.normals[2])) > 1.0   # not parallel
    cup = plan_grasps(make_object("cup"), styles=(3,))
    assert not cup and "orthogonal to the principal axis" in cup.reasons[3]


def test_an_object_too_big_for_the_hand_gets_a_reason():
    plan = plan_grasps(make_object("box", size=(0.4, 0.4, 0.4)))
    assert len(plan) == 0
    assert all("too big for the hand" in reason for reason in plan.reasons.values())
    small_hand = BarrettParams(A2=0.04, A3=0.03)
    opening = hand_reach(small_hand).max_aperture
    wide = make_object("cylinder", radius=0.6 * opening, height=3 * opening)
    plan = plan_grasps(wide, hand=small_hand)
    assert len(plan) == 0
    assert all("too big for the hand" in reason for reason in plan.reasons.values())
    assert plan_grasps(wide)                       # the default hand can take it


def test_plan_grasps_rejects_bad_arguments():
    with pytest.raises(ValueError, match="subset of \\(1, 2, 3\\)"):
        plan_grasps(make_object("sphere"), styles=(4,))
    with pytest.raises(ValueError, match="friction must be finite"):
        plan_grasps(make_object("sphere"), friction=-1)
    with pytest.raises(ValueError, match="degenerate"):
        plan_grasps(make_object("particle"))


def test_a_plan_from_a_given_model_is_the_plan_and_a_wrong_model_is_refused():
    """plan_grasps takes the caller's object_model (the target catalogue computes it once)
    and gives the same grasps; a model of another object is a one-line error."""
    cylinder = make_object("cylinder")
    model = object_model(cylinder)
    own, given = plan_grasps(cylinder, styles=(1,)), plan_grasps(cylinder, styles=(1,),
                                                                  model=model)
    assert len(own) == len(given) > 0
    np.testing.assert_array_equal(own[0].contacts, given[0].contacts)
    with pytest.raises(ValueError, match="model is of sphere, not of cylinder"):
        plan_grasps(cylinder, model=object_model(make_object("sphere")))


def test_a_grasp_is_labelled_by_its_contacts_whichever_search_found_it():
    from dataclasses import replace

    from drake_grasp.grasping.styles import PARALLEL_ANGLE, style_of

    grasp = plan_grasps(make_object("cylinder")).best(1)
    assert grasp.palm is None and style_of(grasp) == 1          # three normals at 120°
    tilt = 0.8 * PARALLEL_ANGLE
    pinch = np.array([[1.0, 0.0, 0.0], [np.cos(tilt), np.sin(tilt), 0.0], [-1.0, 0.0, 0.0]])
    for order in ([0, 1, 2], [2, 0, 1], [1, 2, 0]):           # the lone finger anywhere
        assert style_of(replace(grasp, normals=pinch[order])) == 3
    unopposed = pinch.copy()                                  # the lone finger beside them
    unopposed[2] = [0.0, 1.0, 0.0]
    assert style_of(replace(grasp, normals=unopposed)) == 1
    splayed = pinch.copy()
    splayed[1] = [np.cos(1.5 * PARALLEL_ANGLE), np.sin(1.5 * PARALLEL_ANGLE), 0.0]
    assert style_of(replace(grasp, normals=splayed)) == 1
    palm = plan_grasps(make_object("cylinder"), styles=[2]).best(2)
    assert style_of(palm) == 2 and style_of(replace(palm, style=1)) == 2
