"""Parametric surfaces (eqs. 41-46): normals, centre of mass, meshes, mass properties."""

import numpy as np
import pytest

from drake_grasp.objects import (GRASPABLE, from_function, is_closed, make_object,
                                 mass_properties, particle, plane_patch, table1_cylinder)
from drake_grasp.objects.mesh import winding_numbers


@pytest.mark.parametrize("kind", GRASPABLE)
def test_normals_are_unit_and_outward_against_the_mesh(kind):
    """A step along +N leaves the closed mesh, a step along -N enters it."""
    obj = make_object(kind)
    vertices, triangles = obj.mesh(48)
    assert is_closed(triangles)
    s, t = obj.sample(12, 24)
    # ... and the edges of the square: poles, cap centres, seams.
    s = np.concatenate([s.ravel(), np.repeat([0.0, 1.0], 24), np.full(12, 0.5)])
    t = np.concatenate([t.ravel(), np.tile(np.linspace(0, 1, 24), 2), np.linspace(0, 1, 12)])
    points, normals = obj.points(s, t).reshape(-1, 3), obj.normals(s, t).reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-12)
    step = 1e-3 * obj.size
    outside = winding_numbers(points + step * normals, vertices, triangles)
    inside = winding_numbers(points - step * normals, vertices, triangles)
    np.testing.assert_allclose(outside, 0.0, atol=1e-6)
    np.testing.assert_allclose(inside, 1.0, atol=1e-6)


def test_numeric_normals_of_a_user_surface_match_the_analytic_ones():
    cylinder = make_object("cylinder")
    user = from_function(lambda s, t: cylinder.points(s, t), name="copy", closed=True)
    # Away from the profile's corners (s = 1/6 and 5/6: r, h, r of 0.03, 0.12, 0.03).
    s = np.array([0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95])
    s, t = np.meshgrid(s, np.linspace(0.0, 1.0, 9), indexing="ij")
    np.testing.assert_allclose(user.normals(s, t), cylinder.normals(s, t), atol=1e-7)


@pytest.mark.parametrize("kind", ["cylinder", "bottle", "sphere", "box"])
def test_center_of_mass_is_eq_45(kind):
    obj = make_object(kind)
    n = 600
    s, t = obj.sample(n, n)  # midpoint rule, independent of the Gauss-Legendre nodes
    mean = obj.points(s, t).reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(obj.center_of_mass(), mean, atol=1e-4 * obj.size)


def test_mass_properties_of_cylinder_and_box_match_closed_forms():
    r, h = 0.03, 0.12
    vertices, faces = make_object("cylinder", radius=r, height=h).mesh(64)
    properties = mass_properties(vertices, faces)
    # The mesh is a prism on a regular polygon of n sides inscribed in the circle: its
    # own closed form is exact (area n r² sin θ / 2, polar moment per area r² (2 + cos θ) / 6).
    n = 128
    assert len(vertices) == 2 * n + 2                      # two rings and the caps' centres
    theta = 2 * np.pi / n
    prism = n * r * r * np.sin(theta) / 2 * h
    polar = r * r * (2 + np.cos(theta)) / 6
    assert properties.volume == pytest.approx(prism, rel=1e-12)
    np.testing.assert_allclose(properties.centroid, [0, 0, h / 2], atol=1e-12)
    np.testing.assert_allclose(np.diag(properties.inertia),
                               prism * np.array([polar / 2 + h * h / 12] * 2 + [polar]),
                               rtol=1e-12)
    # Against the round cylinder (docs/results.md): volume -0.040%, Ixx -0.046%, Izz -0.080%.
    volume = np.pi * r * r * h
    round_ = volume * np.array([(3 * r * r + h * h) / 12] * 2 + [r * r / 2])
    assert properties.volume / volume - 1 == pytest.approx(-4.0e-4, abs=0.05e-4)
    np.testing.assert_allclose(np.diag(properties.inertia) / round_ - 1,
                               [-4.6e-4, -4.6e-4, -8.0e-4], atol=0.05e-4)
    size = np.array([0.05, 0.07, 0.11])
    properties = mass_properties(*make_object("box", size=size).mesh(8))
    assert properties.volume == pytest.approx(np.prod(size), rel=1e-12)
    expected = np.prod(size) / 12 * np.array([size[1] ** 2 + size[2] ** 2,
                                              size[0] ** 2 + size[2] ** 2,
                                              size[0] ** 2 + size[1] ** 2])
    np.testing.assert_allclose(properties.inertia, np.diag(expected), atol=1e-15)


def test_frames_of_the_library():
    cylinder = make_object("cylinder", radius=0.03, height=0.1)
    z = cylinder.points(*cylinder.sample(16, 16))[..., 2]
    assert z.min() >= 0 and z.max() <= 0.1                  # origin at the base
    box = make_object("box", size=(0.02, 0.04, 0.06))
    points = box.points(*box.sample(40, 40)).reshape(-1, 3)
    np.testing.assert_allclose(np.abs(points).max(axis=0), [0.01, 0.02, 0.03], atol=1e-4)
    sphere = make_object("sphere", radius=0.05)
    np.testing.assert_allclose(np.linalg.norm(sphere.points(*sphere.sample(8, 8)), axis=-1),
                               0.05)


def test_symmetries():
    assert make_object("bottle").symmetry.kind == "axial"
    assert make_object("sphere").symmetry.kind == "spherical"
    assert len(make_object("box", size=(0.05, 0.06, 0.07)).symmetry.rotations) == 4
    assert len(make_object("box", size=(0.05, 0.05, 0.07)).symmetry.rotations) == 8
    assert len(make_object("box", size=(0.05, 0.05, 0.05)).symmetry.rotations) == 24


def test_pose_difference_is_blind_to_the_symmetries_and_to_nothing_else():
    def pose(rotvec, t):
        from scipy.spatial.transform import Rotation

        T = np.eye(4)
        T[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
        T[:3, 3] = t
        return T

    base = pose([0.1, -0.2, 0.3], [0.1, 0.2, 0.3])
    cylinder = make_object("cylinder", height=0.12).symmetry
    spin = base @ pose([0, 0, 1.3], [0, 0, 0])                  # about the axis
    assert np.allclose(cylinder.difference(spin, base), 0, atol=1e-12)
    # Turned over about mid-height: the base is where the top was, the same solid.
    turned = base @ pose([np.pi, 0, 0], [0, 0, 0.12])
    assert np.allclose(cylinder.difference(turned, base), 0, atol=1e-9)
    tilt = base @ pose([0.01, 0, 0], [0, 0, 0])                 # 0.01 rad about x at the base
    angle, distance = cylinder.difference(tilt, base)
    assert np.isclose(angle, 0.01) and np.isclose(distance, 0.06 * np.sin(0.01), rtol=1e-3)
    bottle = make_object("bottle").symmetry                    # no turning over
    assert np.isclose(bottle.difference(base @ pose([np.pi, 0, 0], [0, 0, 0.22]), base)[0],
                      np.pi)
    box = make_object("box", size=(0.05, 0.06, 0.07)).symmetry
    assert np.allclose(box.difference(base @ pose([0, 0, np.pi], [0, 0, 0]), base), 0,
                       atol=1e-9)
    assert np.isclose(box.difference(base @ pose([0, 0, np.pi / 2], [0, 0, 0]), base)[0],
                      np.pi / 2)
    sphere = make_object("sphere").symmetry
    assert sphere.difference(base @ pose([1, 2, 3], [0, 0, 0]), base) == (0.0, 0.0)


def test_critical_points_of_a_cylinder_are_its_waist_and_cap_centres():
    cylinder = make_object("cylinder", radius=0.03, height=0.12)
    params = cylinder.critical_points()
    points = cylinder.points(params[:, 0], params[:, 1])
    on_waist = np.isclose(points[:, 2], 0.06, atol=1e-6)
    on_axis = np.linalg.norm(points[:, :2], axis=-1) < 1e-6
    assert on_waist.sum() > 10
    assert np.all(on_waist | on_axis)


def test_table_1_objects():
    np.testing.assert_allclose(particle().points(0.3, 0.7), [0.03, 0.04, 0.05])
    side = table1_cylinder(radius=1.0, height=1.0)
    np.testing.assert_allclose(side.points(0.5, 0.25), [0.0, 1.0, 0.5], atol=1e-15)
    np.testing.assert_allclose(side.normals(0.5, 0.25), [0.0, 1.0, 0.0], atol=1e-9)
    patch = plane_patch(unit=1.0)
    np.testing.assert_allclose(patch.points(1.0, 1.0), [1.0, 1.0, 9.0])
    n = patch.normals(0.5, 0.5)
    np.testing.assert_allclose(np.abs(n), np.abs([4, 3, -1]) / np.sqrt(26), atol=1e-9)


def test_bad_surfaces_give_clear_errors():
    with pytest.raises(ValueError, match="degenerate \\(zero-area\\) patch"):
        particle().normals(0.5, 0.5)
    with pytest.raises(ValueError, match="not finite at \\(s, t\\)"), np.errstate(invalid="ignore"):
        from_function(lambda s, t: np.stack([s, t, np.log(s - 0.5)], -1), name="bad")
    with pytest.raises(ValueError, match="must return shape"):
        from_function(lambda s, t: np.stack([s, t], -1), name="flat")
    with pytest.raises(ValueError, match="must lie in \\[0, 1\\]"):
        make_object("sphere").points(1.5, 0.0)
    with pytest.raises(ValueError, match="radius must be a finite length > 0"):
        make_object("cylinder", radius=-0.01)
    with pytest.raises(ValueError, match="size\\[z\\] must be a finite length"):
        make_object("box", size=(0.1, 0.1, 0.0))
    with pytest.raises(ValueError, match="neck_radius"):
        make_object("bottle", radius=0.01, neck_radius=0.02)
    with pytest.raises(ValueError, match="unknown object kind 'teapot'"):
        make_object("teapot")
    with pytest.raises(ValueError, match="unexpected keyword"):
        make_object("sphere", height=0.1)
    with pytest.raises(ValueError, match="profile must be an \\(n, 2\\) array"):
        make_object("surface_of_revolution", profile=[1.0, 2.0])
