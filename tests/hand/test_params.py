"""BarrettParams, configuration checks, and encoder units."""

import numpy as np
import pytest

from drake_grasp.hand import BarrettParams, check_configuration, from_counts, to_counts


def test_defaults_are_barrett_numbers():
    p = BarrettParams()
    assert (p.Aw, p.A1, p.A2, p.A3, p.D3, p.Dw) == (0.025, 0.05, 0.07, 0.05, 0.0095, 0.084)
    assert np.degrees(p.Phi2) == pytest.approx(2.46)
    assert np.degrees(p.Phi3) == pytest.approx(50.0)
    np.testing.assert_allclose(np.degrees(p.upper_limits), [180, 140, 140, 140])


@pytest.mark.parametrize("field, value, message", [
    ("A2", -0.07, "A2 must be finite and > 0"),
    ("A1", 0.0, "A1 must be finite and > 0"),
    ("Dw", np.nan, "Dw must be finite"),
    ("Phi2", np.nan, "Phi2 must be finite"),
    ("Dw", 0.02, "Dw = 0.02 must exceed twice palm_depth"),
    ("pad_thickness", 0.01, r"pad_thickness must lie in \(0, D3"),
    ("inner_range", (1.0, 0.5), "low < high"),
    ("inner_range", (-1.0, 10.0), "0 <= low < high <= π"),
    ("spread_range", 3.0, r"must be \(low, high\)"),
])
def test_bad_params_are_rejected(field, value, message):
    with pytest.raises(ValueError, match=message):
        BarrettParams(**{field: value})


def test_check_configuration_names_the_problem():
    np.testing.assert_array_equal(check_configuration([0.1, 0.2, 0.3, 0.4]),
                                  [0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match=r"q\[2\] = 90 rad \(inner_2\) is outside .* radians"):
        check_configuration([0.0, 0.0, 90.0, 0.0])
    with pytest.raises(ValueError, match=r"non-finite entry nan \(inner_3\)"):
        check_configuration([0.0, 0.0, 0.0, np.nan])
    with pytest.raises(ValueError, match="shape"):
        check_configuration([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q\[1, 0\] = -0.1 rad \(spread\)"):
        check_configuration([[0.0, 0, 0, 0], [-0.1, 0, 0, 0]])
    # Simulated joints overshoot a little: within RANGE_TOLERANCE is accepted.
    check_configuration([-5e-4, 0.0, 0.0, 0.0])


def test_bh8_262_counts_follow_the_paper():
    # Eqs. 32-34: inner = counts/125 degrees, spread = counts/17.5 degrees.
    q = np.radians([180.0, 90.0, 140.0, 0.0])
    np.testing.assert_allclose(to_counts(q), [3150.0, 11250.0, 17500.0, 0.0])


def test_bh8_280_counts():
    q = np.array([2 * np.pi / 17.5, 2 * np.pi / 125, 0.0, 1.0])
    np.testing.assert_allclose(to_counts(q, "BH8-280"),
                               [4096.0, 4096.0, 0.0, 4096 * 125 / (2 * np.pi)])


@pytest.mark.parametrize("model", ["BH8-262", "BH8-280"])
def test_counts_round_trip(model):
    q = np.random.default_rng(5).uniform(0, 2.4, (10, 4))
    np.testing.assert_allclose(from_counts(to_counts(q, model), model), q, atol=1e-15)


def test_ranges_become_hashable_tuples():
    params = BarrettParams(inner_range=[0.0, 2.5])
    assert params.inner_range == (0.0, 2.5)
    hash(params)


def test_counts_reject_bad_input():
    with pytest.raises(ValueError, match="unknown hand model 'BH8-999'"):
        to_counts(np.zeros(4), "BH8-999")
    with pytest.raises(ValueError, match="unknown hand model"):
        to_counts(np.zeros(4), ["BH8-262"])
    with pytest.raises(ValueError, match=r"non-finite entry inf at index \(1,\)"):
        from_counts([0.0, np.inf, 0.0, 0.0])
    np.testing.assert_array_equal(to_counts(np.ones(4), "BH8-282"), to_counts(np.ones(4),
                                                                               "BH8-280"))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 4\)"):
        to_counts([0.0, 1.0])


def test_the_outer_range_must_hold_the_coupled_one():
    assert BarrettParams().outer_range == pytest.approx((0.0, np.pi / 2))
    # The default holds inner_range / 3 for any inner range within [0, π].
    assert BarrettParams(inner_range=(0.0, np.pi)).outer_range[1] > np.pi / 3
    assert BarrettParams(outer_range=np.array([0.0, 1.2])).decoupled_upper_limits[4:] == \
        pytest.approx(1.2)
    with pytest.raises(ValueError, match="outer_range must satisfy 0 <= low < high"):
        BarrettParams(outer_range=(0.5, 0.1))
    with pytest.raises(ValueError, match=r"outer_range \(0.0, 0.5\) must hold inner_range / 3 "
                                         r"= \(0, 0.814487\)"):
        BarrettParams(outer_range=(0.0, 0.5))
    with pytest.raises(ValueError, match="breakaway_torque must be finite and > 0"):
        BarrettParams(breakaway_torque=0.0)
