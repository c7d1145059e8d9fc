"""The wheel ships the models, and package:// URIs resolve from an installed copy."""

import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[1]


def test_every_subpackage_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "drake_grasp").rglob("__init__.py")}
    assert found <= listed, f"add {sorted(found - listed)} to pyproject.toml's packages"


def test_installed_wheel_resolves_the_hand_model(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w",
                    str(tmp_path / "dist"), str(ROOT)], check=True, timeout=300)
    (wheel,) = (tmp_path / "dist").glob("drake_grasp-*.whl")
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(wheel)], check=True, timeout=300)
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
                            cwd=tmp_path, env={"PYTHONPATH": str(target)}, timeout=300)
    assert result.returncode == 0, result.stderr
    package_file, models, actuators = result.stdout.split()
    assert package_file.startswith(str(target))
    assert models == str(target / "drake_grasp" / "models" / "sdf")
    assert actuators == "4"
