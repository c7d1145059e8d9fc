"""The package's layers: imports point one way, from cli at the top down to cga at the
bottom, with no circles; the math and the policy never import pydrake at import time."""

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).parents[1] / "drake_grasp"

#: Each unit's layer: a unit imports only units of lower layers (and itself).
LAYERS = {
    "cga": 0, "vectors": 0,
    "fields": 1, "hand": 1, "objects": 1, "demo": 1,
    "grasping": 2, "strict_yaml": 2, "hold_test": 2,
    "perception": 3,
    "policy": 4,
    "wrist": 5, "servo": 5,
    "systems": 6,
    "config": 7,
    "closed_loop": 8, "drawing": 8, "result": 8,
    "run": 9, "plots": 9,
    "sweep": 10,
    "cli": 11,
    "__main__": 12,
}
#: Units that never import pydrake when imported (hand.model and perception.render load
#: it, and only when asked for).
PURE = ("cga", "fields", "hand", "objects", "grasping", "perception", "policy", "strict_yaml",
        "hold_test")


def unit_of(module):
    """The unit of a module path inside drake_grasp ('perception', 'run', ...)."""
    return module.split(".")[0]


def imports(path):
    """The drake_grasp modules a file imports, relative imports resolved."""
    package = path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                name = ".".join(base[1:] + ((node.module,) if node.module else ()))
            elif node.module and node.module.startswith("drake_grasp"):
                name = node.module.partition(".")[2]
            else:
                continue
            found.append(name if name else node.names[0].name)
        elif isinstance(node, ast.Import):
            found += [alias.name.partition(".")[2] for alias in node.names
                      if alias.name.startswith("drake_grasp.")]
    return found


def test_imports_point_down_the_layers():
    wrong = []
    for path in sorted(PACKAGE.rglob("*.py")):
        source = unit_of(".".join(path.relative_to(PACKAGE).with_suffix("").parts))
        if source == "__init__":
            continue
        for target in imports(path):
            unit = unit_of(target)
            if unit not in LAYERS and not (PACKAGE / unit).exists():
                continue                   # a name the package's __init__ defines
            if unit != source and LAYERS[unit] >= LAYERS[source]:
                wrong.append(f"{path.relative_to(PACKAGE)} imports {target}")
    assert not wrong, wrong
    assert set(LAYERS) >= {unit_of(".".join(p.relative_to(PACKAGE).with_suffix("").parts))
                           for p in PACKAGE.rglob("*.py")} - {"__init__"}


def test_the_math_and_the_policy_never_import_pydrake():
    code = ("import sys\n" + "".join(f"import drake_grasp.{unit}\n" for unit in PURE)
            + "print(sorted(m for m in sys.modules if m.startswith('pydrake')))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
