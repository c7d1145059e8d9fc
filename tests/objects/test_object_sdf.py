"""object_sdf models load into Drake, carry the mesh's mass properties, and come to rest."""

import numpy as np
import pytest
from pydrake.geometry import AddRigidHydroelasticProperties, Box, ProximityProperties
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_grasp.objects import make_object, mass_properties, object_sdf


def drop(obj, sdf, height=0.05, duration=1.0):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=0.001, discrete_contact_approximation="sap"), builder)
    (instance,) = Parser(plant).AddModels(str(sdf))
    table = ProximityProperties()
    AddRigidHydroelasticProperties(0.01, table)
    table.AddProperty("material", "coulomb_friction", CoulombFriction(0.8, 0.8))
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, -0.05]),
                                    Box(1, 1, 0.1), "table", table)
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    body = plant.GetBodyByName(obj.name, instance)
    lowest = obj.points(*obj.sample(40, 40))[..., 2].min()
    plant.SetFreeBodyPose(context, body, RigidTransform([0, 0, height - lowest]))
    simulator.AdvanceTo(duration)
    return plant, body, context


@pytest.mark.parametrize("kind", ["cylinder", "box", "bottle"])
def test_dropped_object_comes_to_rest_on_the_table(kind, tmp_path):
    obj = make_object(kind)
    sdf = object_sdf(obj, mass=0.3, cache_dir=tmp_path)
    plant, body, context = drop(obj, sdf)
    velocity = plant.EvalBodySpatialVelocityInWorld(context, body)
    assert np.linalg.norm(velocity.translational()) < 1e-3
    assert np.linalg.norm(velocity.rotational()) < 1e-2
    X = plant.EvalBodyPoseInWorld(context, body)
    lowest = obj.points(*obj.sample(40, 40))[..., 2].min()
    assert X.translation()[2] + lowest == pytest.approx(0.0, abs=2e-3)   # resting on z = 0
    assert body.default_mass() == pytest.approx(0.3)


def test_sdf_mass_properties_are_the_mesh_ones(tmp_path):
    obj = make_object("bottle")
    sdf = object_sdf(obj, density=800.0, cache_dir=tmp_path)
    plant, body, context = drop(obj, sdf, duration=0.0)
    properties = mass_properties(*obj.mesh(48))
    assert body.default_mass() == pytest.approx(800.0 * properties.volume)
    inertia = body.default_spatial_inertia()
    np.testing.assert_allclose(inertia.get_com(), properties.centroid, atol=1e-12)
    assert plant.HasFrameNamed("object_surface")
    text = sdf.read_text()
    assert "<drake:declare_convex/>" in text          # a bottle has no primitive
    assert "<drake:compliant_hydroelastic/>" in text and "mesh_resolution_hint" in text


def test_models_are_cached_by_their_parameters(tmp_path):
    obj = make_object("cylinder")
    first = object_sdf(obj, cache_dir=tmp_path)
    assert object_sdf(obj, cache_dir=tmp_path) == first
    assert object_sdf(obj, friction=0.3, cache_dir=tmp_path) != first
    assert object_sdf(make_object("cylinder", radius=0.031), cache_dir=tmp_path) != first
    assert "<cylinder>" in first.read_text()


def test_user_surfaces_with_one_name_get_their_own_models(tmp_path):
    from drake_grasp.objects import from_function

    def ball(centre, radius):
        return from_function(lambda s, t: centre + radius * np.stack([
            np.sin(np.pi * s) * np.cos(2 * np.pi * t), np.sin(np.pi * s) * np.sin(
                2 * np.pi * t), -np.cos(np.pi * s)], axis=-1), closed=True)
    first = object_sdf(ball(np.zeros(3), 0.03), mass=0.2, cache_dir=tmp_path)
    moved = object_sdf(ball(np.array([0.1, 0, 0]), 0.03), mass=0.2, cache_dir=tmp_path)
    assert first != moved


def test_object_sdf_rejects_bad_arguments(tmp_path):
    obj = make_object("sphere")
    with pytest.raises(ValueError, match="mass or density, not both"):
        object_sdf(obj, mass=1.0, density=1.0, cache_dir=tmp_path)
    with pytest.raises(ValueError, match="mass must be finite and > 0"):
        object_sdf(obj, mass=-1.0, cache_dir=tmp_path)
    with pytest.raises(ValueError, match="color must be RGBA"):
        object_sdf(obj, color=(2, 0, 0, 1), cache_dir=tmp_path)
    from drake_grasp.objects import particle, plane_patch

    with pytest.raises(ValueError, match="flat or a point"):
        object_sdf(plane_patch(), cache_dir=tmp_path)
    with pytest.raises(ValueError, match="zero size"):
        object_sdf(particle(), cache_dir=tmp_path)


def collision_shape(sdf):
    """The Drake shape of an object model's one collision geometry."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    (instance,) = Parser(plant).AddModels(str(sdf))
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    (geometry,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(
        plant.GetModelInstanceName(instance), instance))
    return inspector.GetShape(geometry), inspector.GetPoseInFrame(geometry)


def test_the_collision_primitive_follows_the_constructor_not_the_name(tmp_path):
    """The library's box gets Drake's Box; a user's surface named "box" (here a ball)
    gets the convex hull of its own mesh, and a disk a Cylinder of its thickness."""
    from pydrake.geometry import Convex, Cylinder

    from drake_grasp.objects import from_function

    shape, _ = collision_shape(object_sdf(make_object("box", size=(0.02, 0.04, 0.06)),
                                          cache_dir=tmp_path))
    assert isinstance(shape, Box) and (shape.width(), shape.depth(), shape.height()) == (
        0.02, 0.04, 0.06)
    shape, pose = collision_shape(object_sdf(make_object("disk", radius=0.05,
                                                         thickness=0.01), cache_dir=tmp_path))
    assert isinstance(shape, Cylinder) and (shape.radius(), shape.length()) == (0.05, 0.01)
    np.testing.assert_allclose(pose.translation(), [0, 0, 0.005])
    ball = from_function(lambda s, t: 0.03 * np.stack([
        np.sin(np.pi * s) * np.cos(2 * np.pi * t), np.sin(np.pi * s) * np.sin(2 * np.pi * t),
        -np.cos(np.pi * s)], axis=-1), name="box", closed=True, periodic_t=True)
    assert ball.primitive is None
    shape, _ = collision_shape(object_sdf(ball, cache_dir=tmp_path))
    assert isinstance(shape, Convex)


def test_a_solid_of_revolution_with_a_neck_collides_as_its_convex_pieces(tmp_path):
    """The bottle's hull would fill its neck's waist; its collision geometry is the
    convex solids between the profile's inflections instead, which together are the
    solid: a point in the waist is outside every piece, as it is outside the bottle."""
    from drake_grasp.objects.sdf import convex_pieces

    bottle = make_object("bottle")
    pieces = convex_pieces(bottle.profile)
    assert len(pieces) > 1
    for piece in pieces:                       # each piece's radius is concave in z
        r, z = piece[1:-1].T
        slopes = np.diff(r) / np.diff(z)
        assert np.all(np.diff(slopes) <= 1e-9)
    side = bottle.profile[1:-1]
    assert sum(len(p) - 2 for p in pieces) == len(side) + len(pieces) - 1   # shared ends
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    (instance,) = Parser(plant).AddModels(str(object_sdf(bottle, cache_dir=tmp_path)))
    plant.Finalize()
    body = plant.GetBodyByName("bottle", instance)
    assert len(plant.GetCollisionGeometriesForBody(body)) == len(pieces)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    # Just outside the narrowest radius of the side, at its height: outside the bottle.
    k = np.argmin(side[1:-1, 0]) + 1
    waist = np.array([side[k, 0] + 0.002, 0.0, side[k, 1]])
    distances = [d.distance for d in query.ComputeSignedDistanceToPoint(waist)]
    assert min(distances) == pytest.approx(0.002, abs=2e-4)


def test_convex_pieces_keep_pointed_ends_and_read_a_profile_either_way():
    from drake_grasp.objects.sdf import convex_pieces

    cones = np.array([[0, 0], [0.03, 0.03], [0.01, 0.06], [0.03, 0.09], [0, 0.12]])
    pieces = convex_pieces(cones)                   # two cones tip to tip, then back out
    assert [(p[0, 1], p[-1, 1]) for p in pieces] == [(0.0, 0.06), (0.06, 0.12)]
    assert [len(p) for p in convex_pieces(cones[::-1])] == [len(p) for p in pieces]
    stepped = np.array([[0, 0], [0.03, 0], [0.03, 0.05], [0.015, 0.05], [0.015, 0.1],
                        [0, 0.1]])
    assert convex_pieces(stepped) == []             # a flat step: the hull is used


def _polygon_area(polygon):
    x, y = np.asarray(polygon).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def test_a_star_shaped_section_is_cut_into_convex_pieces_that_are_the_section():
    from drake_grasp.objects.sdf import section_pieces

    angles = np.linspace(0, 2 * np.pi, 180, endpoint=False)
    radii = 0.04 * (1 + 0.3 * np.cos(3 * angles))         # three lobes, three valleys
    star = np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=-1)
    pieces = section_pieces(star)
    assert len(pieces) > 3
    for piece in pieces:                         # each turns left at every corner
        edges = np.diff(np.vstack([piece, piece[:1]]), axis=0)
        after = np.roll(edges, -1, axis=0)
        assert np.all(edges[:, 0] * after[:, 1] - edges[:, 1] * after[:, 0] >= -1e-12)
    assert sum(_polygon_area(p) for p in pieces) == pytest.approx(_polygon_area(star),
                                                                  rel=1e-12)
    circle = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    assert len(section_pieces(circle)) == 1


def test_a_star_shaped_extrusion_collides_as_its_pieces_not_its_hull(tmp_path):
    """In a valley of the section, a point just outside the surface is outside the
    collision geometry too (the hull would hold it inside)."""
    from drake_grasp.objects import random_object
    from drake_grasp.objects.sdf import section_pieces

    obj = next(o for o in (random_object("extrusion", seed) for seed in range(1000, 1010))
               if len(section_pieces(o.section[0])) > 1)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    (instance,) = Parser(plant).AddModels(str(object_sdf(obj, cache_dir=tmp_path)))
    plant.Finalize()
    body = plant.GetBodyByName(obj.name, instance)
    assert len(plant.GetCollisionGeometriesForBody(body)) == len(section_pieces(obj.section[0]))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    polygon, z0, z1 = obj.section
    k = int(np.argmin(np.linalg.norm(polygon, axis=-1)))         # the deepest valley
    outward = polygon[k] / np.linalg.norm(polygon[k])
    point = np.append(polygon[k] + 0.001 * outward, 0.5 * (z0 + z1))
    distances = [d.distance for d in query.ComputeSignedDistanceToPoint(point)]
    assert min(distances) == pytest.approx(0.001, abs=3e-4)


@pytest.mark.parametrize("section, message", [
    ((np.zeros((2, 2)), 0.0, 0.1), "n >= 3"),
    ((np.array([[1.0, 0.0], [0.0, -1.0], [-1.0, 0.0], [0.0, 1.0]]), 0.0, 0.1),
     "counter-clockwise"),
    ((np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]), 0.1, 0.0), "z0 < z1"),
])
def test_a_bad_section_is_refused_with_what_is_wrong(section, message):
    from drake_grasp.objects import from_function

    def h(s, t):
        return np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), s], axis=-1)

    with pytest.raises(ValueError, match=message):
        from_function(h, "bad", section=section)


def test_a_centre_of_mass_offset_moves_the_plants_centre_of_mass_and_nothing_else(tmp_path):
    obj = make_object("box")
    offset = (0.004, -0.003, 0.008)
    plain = object_sdf(obj, mass=0.3, cache_dir=tmp_path)
    moved = object_sdf(obj, mass=0.3, cache_dir=tmp_path, com_offset=offset)
    assert moved != plain                              # its own cached model
    _, body, _ = drop(obj, moved, duration=0.0)
    properties = mass_properties(*obj.mesh(48))
    np.testing.assert_allclose(body.default_com(), properties.centroid + offset, atol=1e-12)
    assert body.default_mass() == pytest.approx(0.3)
    with pytest.raises(ValueError, match="com_offset"):
        object_sdf(obj, cache_dir=tmp_path, com_offset=(0.0, np.nan, 0.0))
