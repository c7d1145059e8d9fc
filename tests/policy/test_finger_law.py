"""The finger law of eq. (59) alone: the blend, the bounded least-squares step, the limits
(no pydrake)."""

import numpy as np
import pytest

from drake_grasp.fields import ConfigError
from drake_grasp.hand import BarrettKinematics, BarrettParams
from drake_grasp.policy import FingerConfig, FingerLaw

PARAMS = BarrettParams()
MAX_SPEED = np.array(FingerConfig().max_speed)


def test_the_squeeze_waits_for_the_latched_grasp():
    law = FingerLaw(FingerConfig(squeeze=0.1))
    q_target, q_preshape = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.3, 0.4, 0.5, 0.6])
    near = law.blend(q_target, q_preshape, 0.04)         # 2 mm from the target
    assert np.all(near <= q_target + 1e-12)              # never past the contacts
    np.testing.assert_allclose(law.blend(q_target, q_preshape, 0.0), q_target)
    # Latched, ε counts as 0 whatever it is, and the inner joints are squeezed.
    np.testing.assert_allclose(law.blend(q_target, q_preshape, 0.7, latched=True),
                               q_target + [0, 0.1, 0.1, 0.1])


def test_the_blend_of_eq_59_at_an_intermediate_error():
    law = FingerLaw(FingerConfig(squeeze=0.0))
    q_target, q_preshape = np.array([0.3, 1.2, 1.1, 1.0]), np.array([0.1, 0.4, 0.5, 0.6])
    w = np.exp(-0.8 ** 2)
    np.testing.assert_allclose(law.blend(q_target, q_preshape, 0.8),
                               w * q_target + (1 - w) * q_preshape)


def test_a_squeezed_target_is_clipped_to_the_joint_limits():
    law = FingerLaw(FingerConfig(squeeze=0.3))
    top = PARAMS.upper_limits[1]
    blended = law.blend([0.3, top - 0.1, 1.0, 1.0], np.zeros(4), 0.0, latched=True)
    np.testing.assert_allclose(blended, [0.3, top, 1.3, 1.3])


def test_commands_never_pass_the_joint_or_speed_limits():
    rng = np.random.default_rng(0)
    law = FingerLaw()
    for _ in range(5):
        q_target = rng.uniform(-0.5, 3.5, 4)                 # partly beyond the limits
        q = law.start(rng.uniform(PARAMS.lower_limits, PARAMS.upper_limits))
        blend = law.blend(q_target, q, rng.uniform(0, 1))
        for _ in range(100):
            q_next, rate = law.command(q, blend)
            assert np.all(q_next >= PARAMS.lower_limits - 1e-12)
            assert np.all(q_next <= PARAMS.upper_limits + 1e-12)
            assert np.all(np.abs(rate) <= MAX_SPEED + 1e-9), np.abs(rate)
            assert np.all(np.abs(q_next - q) <= MAX_SPEED * law.period + 1e-9)
            q = q_next


def test_the_step_reduces_the_fingertip_error_through_the_cga_jacobian():
    law = FingerLaw()                                        # 10 ms: at most 0.015-0.02 rad
    kinematics = BarrettKinematics()
    q = np.array([0.2, 0.6, 0.6, 0.6])
    near = q + np.array([0.01, 0.008, -0.006, 0.01])         # within one step's reach
    delta = law.step(q, near)
    before = np.linalg.norm(kinematics.fingertip_positions(near)
                            - kinematics.fingertip_positions(q))
    after = np.linalg.norm(kinematics.fingertip_positions(near)
                           - kinematics.fingertip_positions(q + delta))
    assert after < 0.01 * before
    far = q + np.array([0.2, 0.3, -0.3, 0.3])                # beyond it: saturated steps
    delta = law.step(q, far)
    np.testing.assert_allclose(np.abs(delta), MAX_SPEED * law.period, rtol=1e-6)
    assert np.all(np.sign(delta) == np.sign(far - q))


def test_bad_options_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="period must be > 0"):
        FingerLaw(period=0.0)
    with pytest.raises(ConfigError, match=r"fingers.max_speed\[1\] must be in \(0, 20\] rad/s"):
        FingerLaw(FingerConfig(max_speed=[1.0, -1.0, 1.0, 1.0]))
    with pytest.raises(ConfigError, match=r"fingers.squeeze must be in \[0, 0.5\] rad"):
        FingerLaw(FingerConfig(squeeze=-0.1))


def _follow(law, q_target, epsilon, seconds, q=np.array([0.2, 0.3, 0.3, 0.3])):
    """The paper law run with fingers that follow their command exactly."""
    command = q.copy()
    for _ in range(int(round(seconds / law.period))):
        blend = law.blend(q_target, q, epsilon)            # α_a: the actual angles
        command, _ = law.command(command, blend, q)
        q = command
    return q


def test_the_paper_law_closes_the_fingers_at_its_rate_times_e_to_the_minus_eps_squared():
    law = FingerLaw(FingerConfig(law="paper", rate=2.0, squeeze=0.0))
    q_target = np.array([0.2, 0.9, 0.9, 0.9])
    start = np.array([0.2, 0.3, 0.3, 0.3])
    for epsilon in (0.0, 1.0):
        q = _follow(law, q_target, epsilon, 0.5)
        expected = 1 - np.exp(-2.0 * np.exp(-epsilon**2) * 0.5)   # first order, at r w
        closed = (q[1:] - start[1:]) / (q_target[1:] - start[1:])
        np.testing.assert_allclose(closed, expected, atol=0.03)
    far = _follow(law, q_target, 3.0, 0.5)                 # e^(−9): the fingers stay
    np.testing.assert_allclose(far, start, atol=1e-3)


def test_the_paper_law_leads_a_blocked_finger_by_the_squeeze_and_no_more():
    law = FingerLaw(FingerConfig(law="paper", rate=5.0, squeeze=0.12))
    blocked = np.array([0.2, 0.5, 0.5, 0.5])              # the fingers do not move
    command = blocked.copy()
    for _ in range(200):
        blend = law.blend(np.array([0.2, 0.6, 0.6, 0.6]), blocked, 0.0, latched=True)
        command, rate = law.command(command, blend, blocked)
        assert np.all(np.abs(rate) <= MAX_SPEED + 1e-9)
    lead = command - blocked
    np.testing.assert_allclose(lead[1:], 0.12 + MAX_SPEED[1:] * law.period, atol=1e-9)
    # The spread, never squeezed, leads by one tick's step at most.
    spread_blocked = np.array([0.2, 0.5, 0.5, 0.5])
    command = spread_blocked.copy()
    for _ in range(200):
        blend = law.blend(np.array([0.6, 0.5, 0.5, 0.5]), spread_blocked, 0.0, latched=True)
        command, _ = law.command(command, blend, spread_blocked)
    assert command[0] - 0.2 == pytest.approx(MAX_SPEED[0] * law.period)
    with pytest.raises(ValueError, match="q_actual"):
        law.command(command, blend)
    with pytest.raises(ConfigError, match="fingers.law"):
        FingerLaw(FingerConfig(law="literal"))
