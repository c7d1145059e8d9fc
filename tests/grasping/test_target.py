"""Grasp targets (sec. 8): fingertips on the contacts, the paper's closed form, catalogues."""

import copy
import subprocess
import sys

import numpy as np
import pytest

from drake_grasp.cga import to_matrix, translator
from drake_grasp.grasping import (build_target_catalog, object_model, plan_grasps,
                                  refine_style1, solve_target)
from drake_grasp.grasping.planner import support_plane
from drake_grasp.grasping.target import PENETRATION_LIMIT, PREGRASP_DISTANCE, RESIDUAL_LIMIT
from drake_grasp.hand import BarrettKinematics, BarrettParams
from drake_grasp.objects import GRASPABLE, Symmetry, make_object
from drake_grasp.policy import LookupConfig

from drake_grasp.grasping.clearance import HandAndObject

KINEMATICS = BarrettKinematics()


@pytest.fixture(scope="module")
def catalogs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("targets")
    return {kind: build_target_catalog(make_object(kind), cache_dir=folder) for kind in GRASPABLE}


@pytest.mark.parametrize("kind", GRASPABLE)
def test_targets_put_fingertips_on_contacts_within_limits(catalogs, kind):
    catalog = catalogs[kind]
    params = BarrettParams()
    for target in [t for t in catalog.targets if t.wrap is None]:   # style 2: test_wrap.py
        assert target.feasible
        assert np.all(target.q >= params.lower_limits - 1e-12)
        assert np.all(target.q <= params.upper_limits + 1e-12)
        # The dense CGA chain (eqs. 35-39), not the solver's fast path, as the check: the
        # rounded tips' centres x3' one tip radius (D3) out from the contacts.
        centres_W = KINEMATICS.forward(target.q).joint_points[:, 2]
        T = target.T_OH
        centres_O = centres_W @ T[:3, :3].T + T[:3, 3]
        expected = target.grasp.contacts + params.D3 * target.grasp.normals
        # docs/results.md: every feasible target on the planner's contacts within 0.05 mm;
        # one whose contacts slid clear of the object and table within RESIDUAL_LIMIT.
        bound = 0.05e-3 if target.contacts_moved == 0 else RESIDUAL_LIMIT
        assert np.linalg.norm(centres_O - expected, axis=-1).max() <= bound
        assert target.penetration <= 1e-3
        # The pre-grasp pose is 8 cm back from the target, unturned, along the palm's back
        # or straight up, whichever the contact normals gain more along; the pre-shape
        # keeps the target's spread and opens each finger until its rounded tip stands
        # 20 mm (within one grid step) off its contact, by the dense chain again.
        T_pregrasp = to_matrix(target.M_OH_pregrasp)
        np.testing.assert_allclose(T_pregrasp[:3, :3], T[:3, :3], atol=1e-9)
        back = (T_pregrasp[:3, 3] - T[:3, 3]) / 0.08
        np.testing.assert_allclose(np.linalg.norm(back), 1.0, atol=1e-9)
        gains = {"palm": (target.grasp.normals @ -T[:3, 2]).min(),
                 "up": (target.grasp.normals @ [0, 0, 1.0]).min()}
        assert (back @ target.grasp.normals.T).min() >= max(gains.values()) - 1e-9, gains
        assert (np.allclose(back, -T[:3, 2], atol=1e-9) or np.allclose(back, [0, 0, 1], atol=1e-9))
        assert target.q_preshape[0] == target.q[0]
        assert np.all(target.q_preshape[1:] <= target.q[1:])
        open_W = KINEMATICS.forward(target.q_preshape).joint_points[:, 2]
        open_O = open_W @ T[:3, :3].T + T[:3, 3]
        gaps = np.sum((open_O - target.grasp.contacts) * target.grasp.normals, -1) - params.D3
        fully_open = target.q_preshape[1:] == params.lower_limits[1:]
        assert np.all((gaps >= 0.02 - 1e-9) | fully_open), gaps
        assert np.all((gaps <= 0.03) | fully_open), gaps


@pytest.mark.parametrize("kind", GRASPABLE)
def test_the_preshaped_hand_descends_clear_of_the_object_and_its_table(catalogs, kind):
    """The reach of the closed loop, kinematically: the palm on the straight line from the
    pre-grasp (8 cm back) to the target, the fingers at eq. 59's blend of the pre-shape
    and the target's angles before the latch (``q_reach``: a style-2 target's fingers
    hold their pre-shape) for the pose error h / 5 cm of a palm h from the target. The
    hand never reaches into the object or below its table by more than PENETRATION_LIMIT,
    by Drake's signed distances (measured deepest: 0.32 mm, the disk's tips into its
    table at the target; 0.31 mm, the cup, 5 mm before it)."""
    obj = make_object(kind)
    scene = HandAndObject(obj)
    for target in catalogs[kind].targets:
        back = to_matrix(target.M_OH_pregrasp)[:3, 3] - target.T_OH[:3, 3]
        back /= np.linalg.norm(back)
        for h in np.linspace(0.0, PREGRASP_DISTANCE, 17):
            weight = np.exp(-(h / LookupConfig().position_scale) ** 2)
            q = weight * target.q_reach + (1 - weight) * target.q_preshape
            T_OH = to_matrix(translator(h * back) * target.M_OH)
            nearest = min(scene.distances(T_OH, q).values(), default=np.inf)
            assert nearest >= -PENETRATION_LIMIT, (kind, target.grasp.style, h, nearest)


def test_targets_exist_or_say_why(catalogs):
    """Measured: every library object has a target (the disk and the cup by a ring,
    docs/results.md). Every style without one says why."""
    for kind in GRASPABLE:
        assert catalogs[kind].targets, catalogs[kind].reasons
    for kind in GRASPABLE:
        styles = {t.grasp.style for t in catalogs[kind].targets}
        for style in {1, 2, 3} - styles:
            assert catalogs[kind].reasons[style], (kind, style)


@pytest.mark.parametrize("kind", ["cylinder", "box"])
def test_the_papers_closed_form_lands_24_5_mm_off_and_the_refinement_on(catalogs, kind):
    """Eqs. 52-58 alone, before refinement: at most 24.5 mm from the targets (docs/results.md,
    the targets table; tests/grasping/test_closed_form.py tests the equations directly),
    and the refined tips within 0.05 mm."""
    worst = max(target.closed_form_residuals.max() for target in catalogs[kind].targets)
    assert worst == pytest.approx(0.0245, abs=1e-4), worst
    for target in catalogs[kind].targets:
        assert target.residuals.max() < 0.05e-3, target.residuals


def test_unreachable_grasps_are_infeasible_with_a_reason():
    wide = make_object("cylinder", radius=0.2, height=0.1)
    model = object_model(wide)
    angles = 2 * np.pi / 3 * np.arange(3)
    initial = np.stack([np.full(3, 0.5), angles / (2 * np.pi)], axis=-1)
    (grasp,) = refine_style1(model, initial, friction=0.5)      # no reach check
    target = solve_target(wide, grasp)
    assert not target.feasible
    assert "cannot reach" in target.reason


def test_catalogues_are_cached(tmp_path):
    obj = make_object("box")
    first = build_target_catalog(obj, cache_dir=tmp_path)
    assert len(list(tmp_path.iterdir())) == 1
    second = build_target_catalog(obj, cache_dir=tmp_path)
    assert second.seconds == first.seconds and second.cached    # read back, not rebuilt
    np.testing.assert_array_equal(second.targets[0].q, first.targets[0].q)
    assert second.symmetry.kind == obj.symmetry.kind == "discrete"
    build_target_catalog(obj, friction=0.3, cache_dir=tmp_path)
    assert len(list(tmp_path.iterdir())) == 2                   # another key, another file
    # The same shape with another symmetry is planned afresh: its targets differ up to it.
    plain = copy.copy(obj)
    plain.symmetry = Symmetry()
    assert build_target_catalog(plain, cache_dir=tmp_path).symmetry.kind == "none"
    assert len(list(tmp_path.iterdir())) == 3


def test_a_catalogue_tries_the_lower_ranked_candidates_when_the_best_give_no_target(tmp_path):
    """Revolution 191 (a vase with a neck and a flared lip): the links of its two
    best-ranked style-1 grasps reach into it, its third is feasible; it has no style-2 or
    style-3 candidate. The catalogue solves the third rather than closing the hand."""
    from drake_grasp.objects import random_object

    obj = random_object("revolution", 191)
    plan = list(plan_grasps(obj, support=support_plane(obj)))
    assert [g.style for g in plan] == [1, 1, 1]
    assert not any(solve_target(obj, grasp).feasible for grasp in plan[:2])
    catalog = build_target_catalog(obj, cache_dir=tmp_path)
    assert [t.hand_first for t in catalog.targets] == [False]
    heights = np.sort(catalog.targets[0].grasp.contacts[:, 2])
    np.testing.assert_allclose(heights, np.sort(plan[2].contacts[:, 2]), atol=0.01)
    assert 1 not in catalog.reasons


def test_cli_plan_prints_every_style():
    result = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "plan", "--object",
                             "cylinder"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    for text in ("style 1:", "style 2:", "style 3:", "BH8-262 counts", "T_OH",
                 "fingertip residuals"):
        assert text in result.stdout
    bad = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "plan", "--object",
                          "teapot"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "must be a library object" in bad.stderr
    assert "'teapot'" in bad.stderr
    vase = subprocess.run([sys.executable, "-m", "drake_grasp.cli", "plan", "--scenario",
                           "vase", "--style", "1"], capture_output=True, text=True, timeout=300)
    assert vase.returncode == 0, vase.stderr
    assert vase.stdout.startswith("ParametricSurface(surface_of_revolution")


def test_joint_axes_are_the_current_cga_axes():
    from drake_grasp.grasping.target import joint_axes

    q = np.random.default_rng(2).uniform(KINEMATICS.params.lower_limits,
                                         KINEMATICS.params.upper_limits, (50, 4))
    np.testing.assert_allclose(joint_axes(q, KINEMATICS.params),
                               KINEMATICS.forward(q).axes.direction[:, :, 1], atol=1e-12)


def test_the_clearance_refinement_stops_once_placed_or_stalled():
    """A round of refine_with_clearance stops when its residuals say the hand is placed
    (tips, planes, pads and depths within PLACED_*), or when its cost stalls; not while
    either is still off or the cost still falls."""
    from scipy.optimize import OptimizeResult

    from drake_grasp.grasping.target import (PLACED_DEPTH, PLACED_TIPS, STALL_ITERATIONS,
                                             _placed_or_stalled)

    size = 0.1
    placed = np.zeros(24 + 5)
    placed[0] = 0.9 * PLACED_TIPS / size
    placed[-1] = 0.9 * PLACED_DEPTH * 3.0 / size           # CLEARANCE_WEIGHT 3
    callback = _placed_or_stalled(size)
    with pytest.raises(StopIteration):
        callback(OptimizeResult(fun=placed, cost=1.0))
    for off in (0, 10, 12, 28):                            # a tip, a plane, a pad, a depth
        residuals = placed.copy()
        residuals[off] = 3 * max(PLACED_TIPS, PLACED_DEPTH * 3.0) / size
        callback = _placed_or_stalled(size)
        for k in range(3 * STALL_ITERATIONS):              # halves every iteration
            callback(OptimizeResult(fun=residuals, cost=0.5 ** k))
    callback = _placed_or_stalled(size)
    residuals[0] = 1.0
    for k in range(STALL_ITERATIONS):
        callback(OptimizeResult(fun=residuals, cost=1.0 - 1e-4 * k))
    with pytest.raises(StopIteration):
        callback(OptimizeResult(fun=residuals, cost=1.0 - 1e-4 * STALL_ITERATIONS))
