"""The wheel ships the models and the scenarios: an installed copy, run from another
folder, resolves package:// URIs, finds its scenarios by name and simulates."""

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "drake_grasp").rglob("__init__.py")}
    found |= {".".join(p.parent.relative_to(ROOT).parts)
              for p in (ROOT / "drake_grasp").rglob("*.yaml")}
    assert found <= listed, f"add {sorted(found - listed)} to pyproject.toml's packages"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The wheel built from this checkout and installed into a folder of its own."""
    folder = tmp_path_factory.mktemp("wheel")
    # From a copy without build/ (setuptools would pack what an earlier build left there)
    # and without the caches that tests running beside this one write as it copies.
    source = folder / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "*.egg-info", "out", ".pytest_cache", "__pycache__",
        ".mypy_cache", ".ruff_cache", ".hypothesis"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w",
                    str(folder / "dist"), str(source)], check=True, timeout=600)
    (wheel,) = (folder / "dist").glob("drake_grasp-*.whl")
    target = folder / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(wheel)], check=True, timeout=600)
    elsewhere = folder / "elsewhere"
    elsewhere.mkdir()
    env = {"PATH": os.environ["PATH"], "HOME": str(folder), "PYTHONPATH": str(target),
           "DRAKE_GRASP_CACHE": str(folder / "cache")}
    return target, elsewhere, env


@pytest.mark.slow
def test_installed_wheel_resolves_the_hand_model(installed):
    target, elsewhere, env = installed
    code = ("import drake_grasp, pydrake.multibody.plant as p\n"
            "from drake_grasp.hand import add_barrett_hand\n"
            "from drake_grasp.hand.model import model_directory\n"
            "plant = p.MultibodyPlant(0.001)\n"
            "hand = add_barrett_hand(plant, plant.world_frame())\n"
            "plant.Finalize()\n"
            "print(drake_grasp.__file__)\n"
            "print(model_directory())\n"
            "print(plant.num_actuators(hand))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=elsewhere, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    package_file, models, actuators = result.stdout.split()
    assert package_file.startswith(str(target))
    assert models == str(target / "drake_grasp" / "models" / "sdf")
    assert actuators == "7"


@pytest.mark.slow
def test_installed_wheel_simulates_a_shipped_scenario_by_name_from_another_folder(installed):
    target, elsewhere, env = installed
    result = subprocess.run([str(target / "bin" / "drake-grasp"), "simulate", "--scenario",
                             "vase", "--scenario-text", "duration: 1.0"],
                            capture_output=True, text=True, cwd=elsewhere, env=env, timeout=600)
    assert result.returncode == 0, result.stderr
    assert "simulate: scenario vase: ParametricSurface(surface_of_revolution" in result.stdout
    assert "1.0 s simulated" in result.stdout and "last phase approach" in result.stdout
    assert str(ROOT) not in result.stdout + result.stderr
