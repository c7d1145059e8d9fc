"""Scenarios as data: the shipped ones by name, files of named scenarios, text overrides,
a user's own surface, and every bad value refused with its field's path."""

import sys
import textwrap

import numpy as np
import pytest

from drake_grasp.config import (ConfigError, ObjectConfig, Scenario, load_scenario,
                                shipped_scenarios)
from drake_grasp.fields import range_of

from .test_readme import readme_file

#: The README's example module, and a function that is not a surface.
SHAPES = readme_file("shapes.py") + """

def not_a_surface():
    return 3
"""


def test_the_shipped_scenarios_load_by_name_and_the_default_is_the_defaults():
    names = shipped_scenarios()
    assert {"default", "cylinder", "box", "sphere", "disk", "bottle", "cup", "vase"} <= set(names)
    for name in names:
        assert load_scenario(name).make_object() is not None
    assert load_scenario("default").to_yaml() == Scenario().to_yaml()
    assert load_scenario().to_yaml() == Scenario().to_yaml()
    assert load_scenario("box").object.kind == "box"
    assert load_scenario("vase").make_object().profile is not None


def test_a_file_of_named_scenarios_then_text_overrides(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(textwrap.dedent("""
        near:
          object: {kind: box, size: [0.05, 0.05, 0.1]}
          disturbances: [{time: 2.0, offset: [0.02, 0.0, 0.3]}]
        far:
          object: {position: [0.05, 0.2]}
          rig: {rate: 10.0}
    """))
    near = load_scenario("near", filename=path)
    assert near.make_object().dimensions["size"] == (0.05, 0.05, 0.1)
    assert near.disturbances[0].offset == [0.02, 0.0, 0.3]
    far = load_scenario("far", filename=path, text="object: {yaw: 0.3}\nplant: {time_step: 0.001}")
    assert far.object.position == [0.05, 0.2] and far.object.yaw == 0.3
    assert far.rig.rate == 10.0 and far.plant.time_step == 0.001
    assert far.plant.discrete_contact_approximation == "sap"       # the rest kept
    with pytest.raises(ConfigError, match=r"holds 2 scenarios \(near, far\): name one"):
        load_scenario(filename=path)
    with pytest.raises(ConfigError, match="has no scenario 'close'; it has: near, far"):
        load_scenario("close", filename=path)
    single = tmp_path / "single.yaml"
    single.write_text("only: {duration: 5.0}\n")
    assert load_scenario(filename=single).duration == 5.0


def test_a_file_that_is_one_scenario_rather_than_named_ones_is_explained(tmp_path):
    path = tmp_path / "flat.yaml"
    path.write_text("object: {kind: box}\nduration: 5.0\n")
    with pytest.raises(ConfigError, match="its top level names fields of a scenario, "
                                          "object, duration"):
        load_scenario("default", filename=path)
    for text in ("", "# only a comment\n"):
        path.write_text(text)
        with pytest.raises(ConfigError, match="holds no scenarios"):
            load_scenario(filename=path)


@pytest.mark.parametrize("text, message", [
    ("object: {kind: box, kind: sphere}", r"duplicate key 'kind' \(line 1\)"),
    ("objects: {kind: box}", "objects is not a field of the scenario; its fields: object, "),
    ("object: {colour: red}", "object.colour is not a field of object"),
    ("object: {yaw: here}", "object.yaw must be a number; got 'here'"),
    ("object: {yaw: .nan}", r"object.yaw must be in \[-6.28319, 6.28319\] rad; got nan"),
    ("object: {position: here}", "object.position must be a list; got 'here'"),
    ("object: {position: [0.1]}", r"object.position must be 2 numbers"),
    ("object: null", "object must be a mapping of its fields; got null"),
    ("object: {kind: teapot}", "object.kind must be one of"),
    ("object: {mass: 1e-9}", r"object.mass must be in \[0.005, 6\] kg; got 1e-09"),
    ("object: {kind: box, profile: [[0, 0], [0.03, 0], [0.03, 0.1]]}",
     "object.kind and object.profile are both set"),
    ("object: {profile: [[0, 0], [0.03, 0]], size: [0.1, 0.1, 0.1]}",
     "object.dimensions and object.size are for a library kind"),
    ("object: {dimensions: {radius: -1}}",
     r"object.dimensions.radius must be a length in \(0, 1\]"),
    ("object: {function: shapes}", "object.function must read 'module:callable'"),
    ("object: {kind: box, size: [0.05, 0.05]}", r"object.size must be 3 edge lengths"),
    ("object: {size: [0.05, 0.05, 0.1]}", "object.size is a box's edge lengths; this object is a "
                                          "cylinder"),
    ("object: {dimensions: {radiuss: 0.03}}", "object.dimensions.radiuss: a cylinder takes "
                                              "radius, height"),
    ("object: {profile: [[0, 0], [0.03, 0]]}", "object.profile encloses no area"),
    ("object: {symmetry: {kind: none, rotations: [[1, 0, 0]]}}",
     "object.symmetry.rotations are for a discrete or axial symmetry"),
    ("wrist: {start_position: [0, 0.15, -0.5]}", r"wrist.start_position\[2\] must be above"),
    ("plant: {stiction_tolerance: 0}", r"plant.stiction_tolerance must be in \(0, 0.1\]"),
    ("plant: {contact_model: bogus}", "plant.contact_model must be one of 'point'"),
    ("simulator: {integration_scheme: bogus}", "simulator.integration_scheme must be one of"),
    ("simulator: {start_time: 5}", "simulator.start_time must be 0 s; got 5.0 \\(a run's time"),
    ("simulator: {accuracy: 0}", r"simulator.accuracy must be in \(0, 1\]"),
    ("disturbances: {time: 1.0}", "disturbances must be a list; got a mapping"),
    ("disturbances: [{time: 1.0, offset: [0.1]}]", r"disturbances\[0\].offset must be 3 numbers"),
    ("disturbances: [{time: -1.0}]", r"disturbances\[0\].time must be in \[0, 3600\] s"),
    ("hand_rate: 20", r"hand_rate \(20 Hz\) must be at most rig.rate \(15 Hz\)"),
    ("hand_rate: 0", r"hand_rate must be null or in \(0, 240\] Hz; got 0"),
    ("rig: {image_size: [640.5, 480]}", r"rig.image_size\[0\] must be an integer; got 640.5"),
    ("rig: {image_size: [64000, 48000]}",
     r"rig.image_size\[0\] must be an integer in \[16, 4096\]"),
    ("rig: {eye: [0, 0, 1], target: [0, 0, 1]}", "rig.eye and rig.target must differ"),
    ("rig: {rate: 0}", r"rig.rate must be in \(0, 240\] Hz; got 0"),
    ("seed: -1", r"seed must be an integer in \[0, 4294967295\]; got -1"),
    ("control_period: 0.5", r"control_period must be in \[0.0001, 0.1\] s"),
    ("plant: {time_step: 0.0}", r"plant.time_step must be in \[0.0001, 0.01\] s"),
    ("plant: {discrete_contact_approximation: tamsi}", "the hand's couplers need SAP"),
    ("estimator: {min_confidence: 2}", r"estimator.min_confidence must be in \[0, 1\]"),
    ("estimator: {segmentation: depth}", "estimator.segmentation must be one of 'label', 'color'"),
    ("lookup: {styles: [4]}", r"lookup.styles\[0\] must be an integer in \[1, 3\]"),
    ("lookup: {styles: []}", "lookup.styles must list distinct styles"),
    ("sequencer: {hold_time: 0}", r"sequencer.hold_time must be in \(0, 600\] s"),
    ("fingers: {max_speed: [1, 2]}", r"fingers.max_speed must be 4 numbers"),
    ("wrist: {start_rpy: [1, 2]}", r"wrist.start_rpy must be 3 numbers"),
    ("table: {friction: 5}", r"table.friction must be null or in \[0.05, 2\]"),
    ("object: [", r"--scenario-text: not YAML \(line 1\)"),
])
def test_a_bad_value_is_refused_naming_its_field(text, message):
    with pytest.raises(ConfigError, match=message):
        load_scenario(text=text)


def test_ranges_are_declared_once_on_the_fields():
    mass = range_of(ObjectConfig, "mass")
    assert (mass.low, mass.high, mass.unit) == (0.005, 6.0, "kg")
    assert mass.describe() == "in [0.005, 6] kg"


def test_a_users_own_surface_is_imported_with_its_declared_symmetry(tmp_path, monkeypatch):
    (tmp_path / "user_shapes.py").write_text(SHAPES)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    scenario = load_scenario(text="object: {function: 'user_shapes:pebble', "
                                  "arguments: {radius: 0.03}, symmetry: {kind: axial, "
                                  "center: [0, 0, 0.028], rotations: [[3.141592653589793, 0, 0]]}}")
    pebble = scenario.make_object()
    assert pebble.name == "pebble" and pebble.dimensions["radius"] == 0.03
    assert pebble.symmetry.kind == "axial" and len(pebble.symmetry.rotations) == 2
    np.testing.assert_allclose(pebble.symmetry.rotations[1], np.diag([1.0, -1.0, -1.0]),
                               atol=1e-15)
    by_file = load_scenario(text=f"object: {{function: '{tmp_path / 'user_shapes.py'}:pebble'}}")
    # The function declared none: the surface's own, found (objects/symmetry_search.py).
    found = by_file.make_object().symmetry
    assert found.kind == "axial" and len(found.rotations) == 2      # with its turn-over
    for text, message in (
            ("object: {function: 'no_such_module:pebble'}", "cannot import 'no_such_module'"),
            ("object: {function: 'user_shapes:egg'}", "has no callable 'egg'"),
            ("object: {function: 'user_shapes:not_a_surface'}", "must return a ParametricSurface"),
            ("object: {function: 'user_shapes:pebble', arguments: {size: 1.0}}",
             r"pebble\(size\) failed: TypeError"),
            ("object: {function: 'missing.py:pebble'}", "no file")):
        with pytest.raises(ConfigError, match=message):
            load_scenario(text=text)


def test_named_scenarios_share_settings_by_merge_keys_and_a_printed_one_loads_back(tmp_path):
    path = tmp_path / "family.yaml"
    path.write_text(textwrap.dedent("""
        base: &base
          object: {kind: box, mass: 0.3}
          rig: {rate: 10.0}
        heavy:
          <<: *base
          duration: 5.0
        2: {duration: 7.0}
    """))
    heavy = load_scenario("heavy", filename=path)
    assert heavy.object.kind == "box" and heavy.rig.rate == 10.0 and heavy.duration == 5.0
    assert load_scenario("2", filename=path).duration == 7.0          # names are text
    printed = tmp_path / "printed.yaml"
    vase = load_scenario("vase", text="object: {yaw: 0.25}")
    printed.write_text(vase.to_yaml("mine"))
    assert load_scenario(filename=printed).to_yaml() == vase.to_yaml()
    flat = tmp_path / "flat.yaml"
    flat.write_text(vase.to_yaml())
    with pytest.raises(ConfigError, match="a file maps names to scenarios; put them under a name"):
        load_scenario(filename=flat)


def test_a_function_file_is_found_beside_its_scenario_and_leaves_the_path_alone(tmp_path,
                                                                             monkeypatch):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "user_shapes.py").write_text(SHAPES)
    (folder / "pebble.yaml").write_text("pebble: {object: {function: 'user_shapes.py:pebble'}}\n")
    monkeypatch.chdir(tmp_path)                   # not the scenario's folder
    path_before = list(sys.path)
    assert load_scenario(filename="mine/pebble.yaml").make_object().name == "pebble"
    assert sys.path == path_before


def test_an_objects_mass_comes_from_its_density():
    """object.density (kg/m³), when given, sets the simulated mass: density × the volume of
    the solid's mesh (an independent figure: the revolution family's mesh volume)."""
    from pydrake.systems.framework import DiagramBuilder

    from drake_grasp.closed_loop import add_plant, check_scenario
    from drake_grasp.objects.mesh import mass_properties

    scenario = load_scenario(text="object: {family: revolution, seed: 3, density: 700}")
    obj = check_scenario(scenario)
    parts = add_plant(DiagramBuilder(), scenario, obj)
    volume = mass_properties(*obj.mesh(48)).volume
    body = parts.plant.GetBodyByName(obj.name)
    mass = body.default_mass()
    assert mass == pytest.approx(700 * volume, rel=0.01)
    light = load_scenario(text="object: {family: revolution, seed: 3, mass: 0.05}")
    assert add_plant(DiagramBuilder(), light, obj).plant.GetBodyByName(
        obj.name).default_mass() == pytest.approx(0.05)
