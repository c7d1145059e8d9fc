"""ExponentialBlendController alone: eq. (59) and its limits."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_grasp.hand import BarrettKinematics, BarrettParams
from drake_grasp.systems.exponential_blend_controller import MAX_SPEED, ExponentialBlendController

PARAMS = BarrettParams()


def run(q_target, q_actual, error, duration, q_preshape=None, latched=False, **options):
    """Simulate the controller alone with fixed inputs (the pre-shape α_a defaults to the
    actual configuration); the command at every tick."""
    controller = ExponentialBlendController(**options)
    context = controller.CreateDefaultContext()
    controller.GetInputPort("q_target").FixValue(context, q_target)
    controller.GetInputPort("q_preshape").FixValue(
        context, q_actual if q_preshape is None else q_preshape)
    controller.GetInputPort("q_actual").FixValue(context, q_actual)
    controller.GetInputPort("error").FixValue(context, [error])
    controller.GetInputPort("latched").FixValue(context, [float(latched)])
    simulator = Simulator(controller, context)
    simulator.Initialize()
    commands = [context.get_discrete_state(0).value().copy()]
    for t in np.arange(1, int(round(duration / controller.period)) + 1) * controller.period:
        simulator.AdvanceTo(t)
        commands.append(context.get_discrete_state(0).value().copy())
    return controller, context, np.array(commands)


def test_at_the_target_pose_the_fingers_go_to_the_squeezed_target_angles():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.0, 0.2, 0.2, 0.2])
    _, _, commands = run(q_target, q_actual, 0.0, 2.0, latched=True, squeeze=0.1)
    np.testing.assert_allclose(commands[-1, :4], q_target + [0, 0.1, 0.1, 0.1], atol=1e-6)
    np.testing.assert_allclose(commands[-1, 4:], 0.0, atol=1e-6)


def test_far_from_the_target_the_fingers_hold_a_preshape_they_already_have():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.1, 0.4, 0.5, 0.6])
    controller, context, commands = run(q_target, q_actual, 3.0, 0.5)
    assert np.abs(commands[:, :4] - q_actual).max() < 1e-3      # e^(-9) of the way
    # Not yet latched (ε > 0): towards the target unsqueezed.
    np.testing.assert_allclose(controller.get_output_port(1).Eval(context), q_actual +
                               np.exp(-9.0) * (q_target - q_actual))


def test_the_squeeze_waits_for_the_latched_grasp():
    controller = ExponentialBlendController(squeeze=0.1)
    q_target, q_preshape = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.3, 0.4, 0.5, 0.6])
    near = controller.blend(q_target, q_preshape, 0.04)         # 2 mm from the target
    assert np.all(near <= q_target + 1e-12)                    # never past the contacts
    np.testing.assert_allclose(controller.blend(q_target, q_preshape, 0.0), q_target)
    np.testing.assert_allclose(controller.blend(q_target, q_preshape, 0.0, latched=True),
                               q_target + [0, 0.1, 0.1, 0.1])


def test_far_from_the_target_the_fingers_take_the_preshape():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.zeros(4)
    q_preshape = np.array([0.3, 0.7, 0.6, 0.5])
    _, _, commands = run(q_target, q_actual, 3.0, 1.5, q_preshape=q_preshape)
    assert np.abs(commands[-1, :4] - q_preshape).max() < 1e-3    # e^(-9) of the way
    np.testing.assert_allclose(commands[1, :4], MAX_SPEED * 0.01, rtol=1e-6)  # speed-limited


def test_the_blend_of_eq_59_at_an_intermediate_error():
    controller = ExponentialBlendController(squeeze=0.0)
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.1, 0.4, 0.5, 0.6])
    w = np.exp(-0.8 ** 2)
    np.testing.assert_allclose(controller.blend(q_target, q_actual, 0.8),
                               w * q_target + (1 - w) * q_actual)


def test_commands_never_pass_the_joint_or_speed_limits():
    rng = np.random.default_rng(0)
    for _ in range(5):
        q_target = rng.uniform(-0.5, 3.5, 4)                 # partly beyond the limits
        q_actual = rng.uniform(PARAMS.lower_limits, PARAMS.upper_limits)
        controller, _, commands = run(q_target, q_actual, rng.uniform(0, 1), 1.0)
        q, rate = commands[:, :4], commands[:, 4:]
        assert np.all(q >= PARAMS.lower_limits - 1e-12) and np.all(q <= PARAMS.upper_limits + 1e-12)
        assert np.all(np.abs(rate) <= MAX_SPEED + 1e-9), np.abs(rate).max(axis=0)
        steps = np.abs(np.diff(q, axis=0))
        assert np.all(steps <= MAX_SPEED * controller.period + 1e-9)


def test_the_step_reduces_the_fingertip_error_through_the_cga_jacobian():
    controller = ExponentialBlendController()                # 10 ms: at most 0.015-0.02 rad
    kinematics = BarrettKinematics()
    q = np.array([0.2, 0.6, 0.6, 0.6])
    near = q + np.array([0.01, 0.008, -0.006, 0.01])         # within one step's reach
    delta = controller.step(q, near)
    before = np.linalg.norm(kinematics.fingertip_positions(near) - kinematics.fingertip_positions(q))
    after = np.linalg.norm(kinematics.fingertip_positions(near)
                           - kinematics.fingertip_positions(q + delta))
    assert after < 0.01 * before
    far = q + np.array([0.2, 0.3, -0.3, 0.3])                # beyond it: saturated steps
    delta = controller.step(q, far)
    np.testing.assert_allclose(np.abs(delta), MAX_SPEED * controller.period, rtol=1e-6)
    assert np.all(np.sign(delta) == np.sign(far - q))


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="period must be > 0"):
        ExponentialBlendController(period=0.0)
    with pytest.raises(ValueError, match="max_speed must be positive"):
        ExponentialBlendController(max_speed=[1.0, -1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="squeeze must be >= 0"):
        ExponentialBlendController(squeeze=-0.1)
