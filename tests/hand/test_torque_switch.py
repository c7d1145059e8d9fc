"""The TorqueSwitch's drive and clutch (drake_grasp.hand.torque_switch)."""

import numpy as np
import pytest

from drake_grasp.hand.params import BREAKAWAY_RATIO, OUTER_RATIO
from drake_grasp.hand.torque_switch import finger_drive, switch_update

HOLDING = np.zeros(3, dtype=bool)


def test_the_reductions_give_the_documented_ratios():
    assert OUTER_RATIO == pytest.approx(1 / 3)                # 125:1 against 375:1
    assert BREAKAWAY_RATIO == pytest.approx(4 / 3)            # 125:1 against 93.75:1


def test_a_holding_clutch_drives_the_outer_joint_at_a_third():
    drive = finger_drive([0.3, 0.9, 1.5], [1.0, 0.0, -2.0], HOLDING, np.zeros(3))
    np.testing.assert_allclose(drive.inner, [0.3, 0.9, 1.5])
    np.testing.assert_allclose(drive.outer, [0.1, 0.3, 0.5])
    np.testing.assert_allclose(drive.inner_rate, [1.0, 0.0, -2.0])
    np.testing.assert_allclose(drive.outer_rate, [1 / 3, 0.0, -2 / 3])


def test_a_broken_clutch_holds_the_inner_link_and_closes_the_outer_four_times_faster():
    broken = np.array([True, True, False])
    at_break = np.array([0.6, 0.6, 0.6])
    drive = finger_drive([0.9, 0.6, 0.9], [1.0, 1.0, 1.0], broken, at_break)
    np.testing.assert_allclose(drive.inner, [0.6, 0.6, 0.9])
    np.testing.assert_allclose(drive.outer, [0.2 + 0.4, 0.2, 0.3])
    np.testing.assert_allclose(drive.inner_rate, [0.0, 1.0, 1.0])
    np.testing.assert_allclose(drive.outer_rate, [4 / 3, 1 / 3, 1 / 3])
    # Continuous across the breakaway: just past it, the drive is the coupled one.
    just_past = finger_drive([0.6 + 1e-9] * 3, np.zeros(3), broken, at_break)
    np.testing.assert_allclose(just_past.outer, [0.2] * 3, atol=1e-8)
    # An opening command below the breakaway is driven coupled again.
    opened = finger_drive([0.5] * 3, np.zeros(3), broken, at_break)
    np.testing.assert_allclose(opened.inner, [0.5] * 3)
    np.testing.assert_allclose(opened.outer, [0.5 / 3] * 3)


def test_the_clutch_breaks_at_the_breakaway_torque_and_re_engages_when_opened():
    broken, at_break = switch_update(HOLDING, np.zeros(3), [0.4, 0.5, 0.6],
                                     [0.49, 0.5, 0.7], 0.5)
    assert broken.tolist() == [False, True, True]
    np.testing.assert_allclose(at_break, [0.0, 0.5, 0.6])
    # Once broken, the torque no longer matters and the latched command stays ...
    again, kept = switch_update(broken, at_break, [0.45, 0.9, 0.8], [0.6, 0.0, 0.0], 0.5)
    assert again.tolist() == [True, True, True]
    np.testing.assert_allclose(kept, [0.45, 0.5, 0.6])
    # ... until the command opens below it.
    opened, _ = switch_update(again, kept, [0.44, 0.5, 0.59], np.zeros(3), 0.5)
    assert opened.tolist() == [False, True, False]


def test_the_switch_refuses_wrong_shapes():
    with pytest.raises(ValueError, match=r"command must have shape \(3,\)"):
        finger_drive([0.1, 0.2], np.zeros(3), HOLDING, np.zeros(3))
    with pytest.raises(ValueError, match=r"inner_load must have shape \(3,\)"):
        switch_update(HOLDING, np.zeros(3), np.zeros(3), np.zeros(4), 0.5)
