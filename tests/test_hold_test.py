"""The hold test of the field's protocols: its schedule and verdict alone, its force in a
plant, and whole grasps judged by it."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia

from drake_grasp.config import load_scenario
from drake_grasp.fields import ConfigError
from drake_grasp.hold_test import (DIRECTIONS, GRAVITY, HoldTestConfig, HoldTestRecord,
                                   direction_at, force_at)
from drake_grasp.policy import Phase
from drake_grasp.result import judge
from drake_grasp.systems import HoldTestForce


def test_the_force_turns_through_the_six_directions_one_duration_each():
    config = HoldTestConfig(enabled=True, force=2.0, duration=0.5)
    assert config.total_time == 3.0 and HoldTestConfig().total_time == 0.0
    assert [direction_at(config, 0.5 * k + 0.25) for k in range(6)] == list(range(6))
    assert [direction_at(config, 0.5 * k) for k in range(6)] == list(range(6))   # edges
    assert direction_at(config, -0.01) is None and direction_at(config, 3.0) is None
    np.testing.assert_allclose(force_at(config, 1.1, 0.3), [0, 2 * 0.3 * GRAVITY, 0])
    np.testing.assert_allclose(force_at(config, 2.9, 0.3), [0, 0, -2 * 0.3 * GRAVITY])
    assert not np.any(force_at(HoldTestConfig(), 0.1, 0.3))      # not enabled: no force


def _moved(dx=0.0, turn=0.0):
    T = np.eye(4)
    T[:3, :3] = [[np.cos(turn), -np.sin(turn), 0], [np.sin(turn), np.cos(turn), 0], [0, 0, 1]]
    T[0, 3] = dx
    return T


def test_the_record_passes_a_still_object_and_fails_one_that_slips_or_turns():
    config = HoldTestConfig(enabled=True)
    still = HoldTestRecord(config, np.zeros(3), start=np.eye(4))
    for t in np.arange(0.05, 6.0, 0.1):
        still.add(t, _moved(dx=0.002))
    summary = still.summary()
    assert summary["passed"] and summary["complete"]
    assert summary["worst_slip_m"] == pytest.approx(0.002)
    assert [d["direction"] for d in summary["per_direction"]] == [n for n, _ in DIRECTIONS]
    slipped = HoldTestRecord(config, np.zeros(3), start=np.eye(4))
    turned = HoldTestRecord(config, np.zeros(3), start=np.eye(4))
    for t in np.arange(0.05, 6.0, 0.1):
        slipped.add(t, _moved(dx=0.012 if t > 4.0 else 0.0))
        turned.add(t, _moved(turn=np.radians(6.0) if t < 1.0 else 0.0))
    assert not slipped.summary()["passed"] and not turned.summary()["passed"]
    assert slipped.summary()["per_direction"][4]["slip_m"] == pytest.approx(0.012)
    assert turned.summary()["worst_turn_rad"] == pytest.approx(np.radians(6.0))
    partial = HoldTestRecord(config, np.zeros(3), start=np.eye(4))
    partial.add(0.5, np.eye(4))                    # the run ended within the test
    assert not partial.summary()["complete"] and not partial.summary()["passed"]
    held = dict(phase=Phase.DONE, completed=True, ever_found=True, lift=0.1, slip=0.001,
                fallen=0.0, tilt=0.0)
    assert judge(**held, hold_test=partial.summary())[2] == (
        "the hold test did not run through its six directions")


def test_a_grasp_that_fails_the_test_is_not_held_and_says_why():
    held = dict(phase=Phase.DONE, completed=True, ever_found=True, lift=0.1, slip=0.001,
                fallen=0.0, tilt=0.0)
    passed = {"passed": True, "worst_slip_m": 0.001, "worst_turn_rad": 0.01}
    failed = {"passed": False, "worst_slip_m": 0.03, "worst_turn_rad": 0.2}
    assert judge(**held, hold_test=passed)[0]
    ok, reason, why = judge(**held, hold_test=failed)
    assert not ok and reason == "failed the hold test" and "30.0 mm" in why


def _body():
    plant = MultibodyPlant(0.001)
    body = plant.AddRigidBody("thing", SpatialInertia.SolidBoxWithMass(0.4, 0.05, 0.05, 0.05))
    plant.Finalize()
    return body


def test_the_force_system_pushes_at_the_centre_of_mass_only_during_the_test():
    body = _body()
    config = HoldTestConfig(enabled=True, duration=0.5)
    system = HoldTestForce(config, body, 0.01)
    context = system.CreateDefaultContext()
    system.phase_input.FixValue(context, [float(Phase.HOLD)])
    state = context.get_mutable_discrete_state()
    system.Update(context, state)                 # no test yet: no force
    assert system.force_output.Eval(context) == []
    context.SetTime(2.0)
    system.phase_input.FixValue(context, [float(Phase.TEST)])
    system.Update(context, context.get_mutable_discrete_state())
    context.SetTime(2.6)                          # 0.6 s in: the second direction, -x
    (force,) = system.force_output.Eval(context)
    assert force.body_index == body.index()
    np.testing.assert_allclose(force.F_Bq_W.translational(), [-0.4 * GRAVITY, 0, 0])
    np.testing.assert_allclose(force.p_BoBq_B, body.default_com())
    context.SetTime(5.1)                          # after the six directions
    assert system.force_output.Eval(context) == []


def test_the_scenario_checks_the_test_and_the_noise():
    with pytest.raises(ConfigError, match="hold_test.force"):
        load_scenario(text="hold_test: {enabled: true, force: -1.0}")
    with pytest.raises(ConfigError, match="rig.noise.*label"):
        load_scenario(text="rig: {noise: 4.0}")
    with pytest.raises(ConfigError, match=r"hold_test.duration must be in \[0.5, 60\] s"):
        load_scenario(text="hold_test: {enabled: true, duration: 0.1}")
    with pytest.raises(ConfigError, match="fingers.rate .* times control_period"):
        load_scenario(text="{fingers: {rate: 50.0}, control_period: 0.05}")
    with pytest.raises(ConfigError, match="hold_test.duration"):
        HoldTestForce(HoldTestConfig(duration=0.0), _body(), 0.01)
    assert load_scenario(text="{rig: {noise: 4.0}, estimator: {segmentation: color}}"
                         ).rig.noise == 4.0
