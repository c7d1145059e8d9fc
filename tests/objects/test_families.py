"""The seeded object families: sizes, normals against independent constructions, mass
properties against closed forms, symmetries, models that load into Drake."""

import numpy as np
import pytest
from scipy.special import beta

from drake_grasp.config import ConfigError, load_scenario
from drake_grasp.objects import (FAMILIES, is_closed, mass_properties, object_sdf,
                                 random_object)
from drake_grasp.objects.families import HEIGHT, WIDTH
from drake_grasp.objects.mesh import distance_to_mesh

SEEDS = range(5)


def interior(obj, n=400, seed=0):
    """Surface parameters away from the poles, seams and caps' edges."""
    rng = np.random.default_rng(seed)
    return rng.uniform(0.05, 0.95, n), rng.uniform(0.0, 1.0, n)


@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_is_seeded_and_sized_for_the_hand(family):
    for seed in SEEDS:
        obj = random_object(family, seed)
        again = random_object(family, seed)
        s, t = obj.sample(30, 30)
        np.testing.assert_array_equal(obj.points(s, t), again.points(s, t))
        points = obj.points(s, t).reshape(-1, 3)
        extent = points.max(axis=0) - points.min(axis=0)
        assert WIDTH[0] <= extent[:2].max() <= WIDTH[1] + 1e-9, (obj, extent)
        assert HEIGHT[0] <= extent[2] <= HEIGHT[1], (obj, extent)
        vertices, triangles = obj.mesh(32)
        assert obj.closed and is_closed(triangles)
    assert random_object(family, 0).name == f"{family}_0"
    assert not np.allclose(random_object(family, 0).points(0.5, 0.3),
                           random_object(family, 1).points(0.5, 0.3))


def test_superellipsoid_normals_are_the_gradient_of_its_inside_outside_function():
    obj = random_object("superellipsoid", 3)
    d = obj.dimensions
    a, b, c, e1, e2 = d["a"], d["b"], d["c"], d["e1"], d["e2"]
    p = obj.points(*interior(obj))
    x, y, z = np.abs(p).T / np.array([[a], [b], [c]])
    inside = (x ** (2 / e2) + y ** (2 / e2)) ** (e2 / e1) + z ** (2 / e1)
    np.testing.assert_allclose(inside, 1.0, atol=1e-12)              # on the surface
    xy = x ** (2 / e2) + y ** (2 / e2)
    gradient = np.sign(p) * np.stack([
        (2 / e1) * xy ** (e2 / e1 - 1) * x ** (2 / e2 - 1) / a,
        (2 / e1) * xy ** (e2 / e1 - 1) * y ** (2 / e2 - 1) / b,
        (2 / e1) * z ** (2 / e1 - 1) / c], axis=-1)
    gradient /= np.linalg.norm(gradient, axis=-1, keepdims=True)
    normals = obj.normals(*interior(obj))
    assert np.abs(np.sum(normals * gradient, axis=-1) - 1).max() < 1e-6


def test_rounded_box_normals_are_the_gradient_of_its_signed_distance():
    obj = random_object("box", 2)
    half, rounding = np.array(obj.dimensions["size"]) / 2, obj.dimensions["rounding"]
    p = obj.points(*interior(obj))
    q = np.abs(p) - (half - rounding)
    outside = np.maximum(q, 0.0)
    distance = np.linalg.norm(outside, axis=-1) + np.minimum(q.max(axis=-1), 0) - rounding
    np.testing.assert_allclose(distance, 0.0, atol=1e-12)
    flat = np.eye(3)[np.argmax(q, axis=-1)]
    length = np.linalg.norm(outside, axis=-1, keepdims=True)
    gradient = np.sign(p) * np.where(length > 1e-12, outside / np.maximum(length, 1e-300), flat)
    normals = obj.normals(*interior(obj))
    # Where a flat face meets a rounded edge the curvature jumps: differences straddling
    # it are off by more, so compare the samples a little way from those lines.
    clear = np.all((np.abs(q) > 1e-3) | (q < -1e-3), axis=-1)
    assert clear.sum() > 100
    assert np.abs(np.sum(normals * gradient, axis=-1) - 1)[clear].max() < 1e-6


@pytest.mark.parametrize("family", ["extrusion", "revolution"])
def test_analytic_normals_agree_with_finite_differences_of_the_points(family):
    obj = random_object(family, 4)
    s, t = interior(obj)
    step = 1e-6
    Hs = (obj.points(np.clip(s + step, 0, 1), t) - obj.points(s - step, t)) / (2 * step)
    Ht = (obj.points(s, (t + step) % 1.0) - obj.points(s, (t - step) % 1.0)) / (2 * step)
    numeric = np.cross(Hs, Ht) * obj.orientation
    norms = np.linalg.norm(numeric, axis=-1, keepdims=True)
    smooth = norms[:, 0] > 1e-6                                     # not on a cap's centre
    numeric = numeric[smooth] / norms[smooth]
    normals = obj.normals(s, t)[smooth]
    # Along the same line (the finite differences do not know eq. 42's sign) ...
    agree = np.abs(np.sum(normals * numeric, axis=-1))
    # ... but where a difference straddles a kink of the profile (a cap's rim).
    assert np.mean(agree > 1 - 1e-6) > 0.97
    # And outward, on average (the solid need not be convex).
    points = obj.points(s, t)[smooth]
    assert np.mean(np.sum(normals * (points - points.mean(axis=0)), axis=-1)) > 0


def test_volumes_match_closed_forms():
    """Each family's mesh volume against the solid's own closed form."""
    se = random_object("superellipsoid", 1).dimensions
    a, b, c, e1, e2 = se["a"], se["b"], se["c"], se["e1"], se["e2"]
    exact = 2 * a * b * c * e1 * e2 * beta(e1 / 2 + 1, e1) * beta(e2 / 2, e2 / 2)
    measured = mass_properties(*random_object("superellipsoid", 1).mesh(64)).volume
    assert measured == pytest.approx(exact, rel=0.01)
    box = random_object("box", 1)
    A, B, C = np.array(box.dimensions["size"]) - 2 * box.dimensions["rounding"]
    r = box.dimensions["rounding"]
    exact = (A * B * C + 2 * r * (A * B + B * C + C * A) + np.pi * r * r * (A + B + C)
             + 4 / 3 * np.pi * r ** 3)
    assert mass_properties(*box.mesh(64)).volume == pytest.approx(exact, rel=0.01)
    ex = random_object("extrusion", 1)
    d = ex.dimensions
    theta = np.linspace(0, 2 * np.pi, 20001)
    radius = d["r0"] * (1 + sum(a * np.cos(k * theta + p) for a, k, p in
                                zip(d["amplitude"], (2, 3, 4), d["phase"])))
    exact = 0.5 * np.trapezoid(radius ** 2, theta) * d["height"]
    assert mass_properties(*ex.mesh(64)).volume == pytest.approx(exact, rel=0.01)
    rev = random_object("revolution", 1)
    z = np.linspace(0, rev.dimensions["height"], 20001)
    radius = np.interp(z, rev.profile[:, 1], rev.profile[:, 0])   # the piecewise profile
    exact = np.pi * np.trapezoid(radius ** 2, z)
    assert mass_properties(*rev.mesh(64)).volume == pytest.approx(exact, rel=0.01)


@pytest.mark.parametrize("family", FAMILIES)
def test_every_declared_symmetry_maps_the_surface_onto_itself(family):
    obj = random_object(family, 2)
    vertices, triangles = obj.mesh(48)
    points = obj.points(*interior(obj, 200)).reshape(-1, 3)
    rotations = obj.symmetry.rotations if obj.symmetry.kind == "discrete" else [np.eye(3)]
    if obj.symmetry.kind == "axial":
        angle = 2 * np.pi / 7
        rotations = [np.array([[np.cos(angle), -np.sin(angle), 0],
                               [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])]
    # The mesh is inscribed: points of the surface lie up to its chord error off it.
    chord = distance_to_mesh(points, vertices, triangles).max()
    for rotation in rotations:
        moved = (points - obj.symmetry.center) @ np.asarray(rotation).T + obj.symmetry.center
        assert distance_to_mesh(moved, vertices, triangles).max() <= 1.5 * chord + 1e-6
    if obj.symmetry.kind == "none":           # and a turn that is no symmetry moves it off
        turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        assert distance_to_mesh(points @ turn.T, vertices, triangles).max() > 3 * chord


@pytest.mark.parametrize("family", FAMILIES)
def test_a_family_object_loads_into_drake_with_its_mesh_mass(family, tmp_path):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    obj = random_object(family, 0)
    plant = MultibodyPlant(0.001)
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj, density=500.0,
                                                           cache_dir=tmp_path)))
    plant.Finalize()
    body = plant.GetBodyByName(obj.name, instance)
    volume = mass_properties(*obj.mesh(48)).volume
    assert body.default_mass() == pytest.approx(500.0 * volume, rel=1e-9)


def test_bad_families_and_seeds_are_refused_in_one_line():
    with pytest.raises(ValueError, match="unknown object family 'blob'; known: superell"):
        random_object("blob", 0)
    for seed in (-1, 2**32, 1.5, True):
        with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 4294967295\]"):
            random_object("box", seed)
    assert load_scenario(text="object: {family: extrusion, seed: 7}").object.make().name == (
        "extrusion_7")
    with pytest.raises(ConfigError, match="object.seed is the seed of a family's object"):
        load_scenario(text="object: {seed: 7}")
    with pytest.raises(ConfigError, match="object.kind and object.family are both set"):
        load_scenario(text="object: {kind: box, family: box}")


def test_the_command_line_takes_a_family_object(capsys):
    from drake_grasp import cli

    assert cli.main(["plan", "--object", "revolution:3", "--style", "2"]) == 0
    assert "revolution_3" in capsys.readouterr().out
    with pytest.raises(SystemExit) as stop:
        cli.main(["plan", "--object", "blob:3"])
    assert stop.value.code == 2
    assert "--object: FAMILY:SEED: --object.family must be one of" in capsys.readouterr().err


SHAPES = {"cylinder": ("axial", 2), "box": ("discrete", 8), "sphere": ("spherical", 1),
          "disk": ("axial", 2), "bottle": ("axial", 1), "cup": ("axial", 1)}


@pytest.mark.parametrize("kind", list(SHAPES))
def test_the_symmetry_search_finds_the_librarys_declared_symmetries(kind):
    from drake_grasp.objects import find_symmetry, make_object

    obj = make_object(kind)
    found = find_symmetry(obj)
    assert (found.kind, len(found.rotations)) == SHAPES[kind]
    assert (found.kind, len(found.rotations)) == (obj.symmetry.kind, len(obj.symmetry.rotations))
    if found.kind == "axial":
        assert abs(found.axis @ obj.symmetry.axis) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("family", FAMILIES)
def test_the_symmetry_search_finds_each_familys_symmetry(family):
    from drake_grasp.objects import find_symmetry

    from drake_grasp.objects import check_symmetry

    for seed in range(3):
        obj = random_object(family, seed)
        found = find_symmetry(obj)
        check_symmetry(obj, found)                    # what it found holds
        if obj.symmetry.kind == "none":               # an extrusion may have a little more
            continue
        assert found.kind == obj.symmetry.kind, (obj.name, found.kind)
        assert len(found.rotations) == len(obj.symmetry.rotations), obj.name
    # A generic extrusion has none.
    if family == "extrusion":
        assert find_symmetry(random_object(family, 1)).kind == "none"


def test_an_undeclared_symmetry_is_found_and_a_wrong_declaration_refused(tmp_path):
    """The README's egg comes without a symmetry: a scenario finds its axis (the estimator
    would otherwise call its views ambiguous). A quarter turn about x declared is refused."""
    (tmp_path / "egg.py").write_text(
        "import numpy as np\nfrom drake_grasp.objects import from_function\n"
        "def egg():\n    return from_function(lambda s, t: np.stack([\n"
        "        0.03 * np.sin(np.pi * s) * np.cos(2 * np.pi * t),\n"
        "        0.03 * np.sin(np.pi * s) * np.sin(2 * np.pi * t),\n"
        "        -0.045 * np.cos(np.pi * s)], axis=-1), name='egg', closed=True)\n")
    found = load_scenario(text=f"object: {{function: '{tmp_path}/egg.py:egg'}}").object.make()
    assert found.symmetry.kind == "axial"
    np.testing.assert_allclose(np.abs(found.symmetry.axis), [0, 0, 1], atol=1e-6)
    with pytest.raises(ConfigError, match=r"object.symmetry: the declared discrete symmetry "
                                          r"does not hold for 'egg': a turn of 90°"):
        load_scenario(text=f"object: {{function: '{tmp_path}/egg.py:egg', symmetry: "
                           "{kind: discrete, rotations: [[1.5707963, 0, 0]]}}").object.make()
