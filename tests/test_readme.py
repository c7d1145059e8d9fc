"""The README's Python examples run and print what the README says; its example files
are what the tests of a user's own surface use."""

import contextlib
import io
import re
from pathlib import Path

import pytest

README = Path(__file__).parents[1] / "README.md"


def run_blocks():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    outputs = []
    for block in blocks:
        output = io.StringIO()
        with contextlib.redirect_stdout(output):
            exec(compile(block, "README.md", "exec"), {})
        outputs.append(output.getvalue().splitlines())
    return outputs


def readme_file(name):
    """The README's code block that starts with the comment ``# <name>``: an example
    file shown whole."""
    for block in re.findall(r"```\w*\n(.*?)```", README.read_text(), flags=re.S):
        if block.startswith(f"# {name}"):
            return block
    raise KeyError(f"README.md has no block for {name}")


@pytest.mark.slow                                # one block runs a whole closed loop
def test_readme_examples_run_and_their_comments_hold(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(README.parent))
    monkeypatch.chdir(tmp_path)                  # the pose example writes ar.png
    cga, hand, grasps, targets, pose, loop, shapes = run_blocks()
    assert cga[0] == "[1.  1.  0.5]"
    assert hand[0] == "True"
    assert hand[1] == "[ 501. 7162. 8594. 5730.]"
    assert grasps[0].endswith("(3, 3) True") and grasps[1] == "[]" and grasps[2] == "True"
    assert targets == ["True True"]
    assert pose == ["True True True", "True"]
    assert loop == ["True 2 True"]
    assert shapes == []
    assert (tmp_path / "ar.png").stat().st_size > 1000


def test_every_picture_the_readme_shows_is_there():
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", README.read_text())
    assert pictures and all((README.parent / path).is_file() for path in pictures), pictures
