"""The runnable examples start, check themselves and exit when asked."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]

pytestmark = pytest.mark.slow


def test_hand_sliders_runs_headless_and_records(tmp_path):
    record = tmp_path / "hand.html"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "hand_sliders.py"), "--test", "--record",
         str(record)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "largest plant/CGA fingertip mismatch" in result.stdout
    assert record.stat().st_size > 100_000  # a self-contained page with scripts inlined


def test_hand_sliders_exits_after_its_duration():
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "hand_sliders.py"), "--duration", "0.5"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "open http://localhost:" in result.stdout


def test_hand_sliders_rejects_a_bad_duration():
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "hand_sliders.py"), "--duration", "-1"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 2
    assert "--duration must be positive" in result.stderr


def test_grasp_styles_draws_and_saves_a_png(tmp_path):
    png = tmp_path / "grasps.png"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "grasp_styles.py"), "--object", "cup",
         "--png", str(png), "--test"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "style 1: epsilon (Ferrari-Canny)" in result.stdout and "style 2: none" in result.stdout
    assert png.stat().st_size > 10_000


def test_render_target_draws_a_wrapped_style_2_grasp(tmp_path):
    png = tmp_path / "wrap.png"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "render_target.py"), "--object", "box",
         "--style", "2", "--png", str(png)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "style 2" in result.stdout and "broken away: [1, 2]" in result.stdout
    assert png.stat().st_size > 10_000
    missing = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "render_target.py"), "--object", "cup",
         "--style", "2", "--png", str(png)], capture_output=True, text=True, timeout=300)
    assert missing.returncode == 1 and "has no style-2 target" in missing.stderr


def test_grasp_targets_draws_and_saves_a_png(tmp_path):
    png = tmp_path / "targets.png"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "grasp_targets.py"), "--object", "box",
         "--png", str(png), "--test"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "style 3: q (deg)" in result.stdout and "style 2: q (deg)" in result.stdout
    assert "style 1: none" in result.stdout        # its style-1 search found only pinches
    assert png.stat().st_size > 10_000


def largest_error(stdout):
    """(deg, mm, frames not found, frames) from pose_tracking's summary line."""
    match = re.search(r"largest error of the frames found ([\d.]+) deg, ([\d.]+) mm; "
                      r"(\d+) of (\d+) frames not found", stdout)
    assert match, stdout
    return float(match[1]), float(match[2]), int(match[3]), int(match[4])


def test_pose_tracking_tracks_a_moving_object_and_saves_ar_frames(tmp_path):
    record = tmp_path / "tracking.html"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "pose_tracking.py"), "--object", "cylinder",
         "--duration", "0.5", "--ar", str(tmp_path), "--record", str(record)],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    degrees, millimetres, missed, frames = largest_error(result.stdout)
    assert (missed, frames) == (0, 8), result.stdout
    assert degrees < 1.0 and millimetres < 3.0, result.stdout
    assert len(list(tmp_path.glob("ar_cylinder_*.png"))) == 2
    assert record.stat().st_size > 100_000


def test_pose_tracking_with_a_moving_rig_keeps_the_still_object_in_place():
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "pose_tracking.py"), "--object", "box",
         "--move", "rig", "--segmentation", "label", "--duration", "0.4"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    _, millimetres, missed, frames = largest_error(result.stdout)
    assert (missed, frames) == (0, 7) and millimetres < 2.0, result.stdout


def test_pose_tracking_rejects_a_bad_rate():
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "pose_tracking.py"), "--rate", "0"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and "--duration and --rate must be positive" in result.stderr


def test_family_grasps_draws_one_grasp_per_family(tmp_path):
    html = tmp_path / "families.html"
    result = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "family_grasps.py"), "--html", str(html),
         "--test"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    for family in ("superellipsoid", "revolution", "box", "extrusion"):
        assert re.search(rf"^{family}_\d+: style [123], q \(deg\)", result.stdout, re.M), \
            result.stdout
    assert html.stat().st_size > 100_000
