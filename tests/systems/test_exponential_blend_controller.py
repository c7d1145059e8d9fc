"""ExponentialBlendController alone: fixed inputs on its ports, its command over time."""

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_grasp.policy import FingerConfig
from drake_grasp.systems import ExponentialBlendController

MAX_SPEED = np.array(FingerConfig().max_speed)


def run(q_target, q_actual, epsilon, duration, q_preshape=None, latched=False, squeeze=0.12,
        finger_goal=None):
    """Simulate the controller alone with fixed inputs (the pre-shape α_a defaults to the
    actual configuration; the horizon's ``finger_goal`` is unconnected if None); the command
    at every tick."""
    controller = ExponentialBlendController(FingerConfig(squeeze=squeeze))
    context = controller.CreateDefaultContext()
    controller.q_target_input.FixValue(context, q_target)
    controller.q_preshape_input.FixValue(context, q_actual if q_preshape is None else q_preshape)
    controller.q_actual_input.FixValue(context, q_actual)
    controller.epsilon_input.FixValue(context, [epsilon])
    controller.latched_input.FixValue(context, [float(latched)])
    if finger_goal is not None:
        controller.finger_goal_input.FixValue(context, finger_goal)
    simulator = Simulator(controller, context)
    simulator.Initialize()
    commands = [controller.q_desired_output.Eval(context).copy()]
    period = controller.law.period
    for t in np.arange(1, int(round(duration / period)) + 1) * period:
        simulator.AdvanceTo(t)
        commands.append(controller.q_desired_output.Eval(context).copy())
    return controller, context, np.array(commands)


def test_the_first_command_is_the_measured_configuration():
    q_actual = np.array([0.1, 0.4, 0.5, 0.6])
    _, _, commands = run(np.array([0.3, 1.2, 1.1, 1.0]), q_actual, 0.0, 0.0)
    np.testing.assert_array_equal(commands[0], np.r_[q_actual, np.zeros(4)])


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
    np.testing.assert_allclose(controller.q_blend_output.Eval(context),
                               q_actual + np.exp(-9.0) * (q_target - q_actual))


def test_far_from_the_target_the_fingers_take_the_preshape():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.zeros(4)
    q_preshape = np.array([0.3, 0.7, 0.6, 0.5])
    _, _, commands = run(q_target, q_actual, 3.0, 1.5, q_preshape=q_preshape)
    assert np.abs(commands[-1, :4] - q_preshape).max() < 1e-3    # e^(-9) of the way
    np.testing.assert_allclose(commands[1, :4], MAX_SPEED * 0.01, rtol=1e-6)  # speed-limited


def test_before_the_latch_the_fingers_step_towards_the_horizons_goal():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.zeros(4)
    finger_goal = np.array([0.0, 0.5, 0.02, 0.0])
    controller, context, commands = run(q_target, q_actual, 0.0, 0.5, finger_goal=finger_goal)
    np.testing.assert_allclose(commands[-1, :4], finger_goal, atol=1e-6)
    np.testing.assert_allclose(commands[1, :4], [0.0, 0.02, 0.02, 0.0], atol=1e-4)  # at speed
    # α_d, which the horizon takes as its goal, is still eq. 59's.
    np.testing.assert_allclose(controller.q_blend_output.Eval(context), q_target)


def test_without_a_plan_or_once_latched_the_fingers_take_eq_59():
    q_target, q_actual = np.array([0.3, 1.2, 1.1, 1.0]), np.zeros(4)
    _, _, no_plan = run(q_target, q_actual, 0.0, 1.5, finger_goal=np.full(4, np.nan))
    np.testing.assert_allclose(no_plan[-1, :4], q_target, atol=1e-6)
    _, _, latched = run(q_target, q_actual, 0.0, 1.5, latched=True, squeeze=0.1,
                        finger_goal=np.array([0.0, 0.5, 0.5, 0.5]))
    np.testing.assert_allclose(latched[-1, :4], q_target + [0, 0.1, 0.1, 0.1], atol=1e-6)
