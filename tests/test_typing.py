"""The package is typed: every public function, method and class carries hints, and mypy
passes on it (`[tool.mypy]` in pyproject.toml)."""

import importlib
import inspect
import pkgutil
import subprocess
import sys
from pathlib import Path

import drake_grasp

ROOT = Path(__file__).parents[1]


def modules():
    for info in pkgutil.walk_packages(drake_grasp.__path__, "drake_grasp."):
        if info.name.endswith("__main__"):
            continue
        yield importlib.import_module(info.name)


def unannotated(function, where):
    """The parameters (and the return) of ``function`` without a hint."""
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):
        return []
    missing = [f"{where}({name})" for name, parameter in signature.parameters.items()
               if name not in ("self", "cls") and parameter.kind not in
               (parameter.VAR_POSITIONAL, parameter.VAR_KEYWORD)
               and parameter.annotation is inspect.Parameter.empty]
    if signature.return_annotation is inspect.Signature.empty:
        missing.append(f"{where} -> ?")
    return missing


def test_every_public_function_and_method_is_annotated():
    missing = []
    for module in modules():
        for name, value in vars(module).items():
            if name.startswith("_") or getattr(value, "__module__", None) != module.__name__:
                continue
            where = f"{module.__name__}.{name}"
            if inspect.isfunction(value):
                missing += unannotated(value, where)
            elif inspect.isclass(value):
                for attribute, member in vars(value).items():
                    if attribute.startswith("_") and attribute != "__init__":
                        continue
                    if isinstance(member, property):
                        member = member.fget
                    elif isinstance(member, (staticmethod, classmethod)):
                        member = member.__func__
                    if inspect.isfunction(member) and member.__qualname__.startswith(
                            value.__qualname__):
                        missing += unannotated(member, f"{where}.{attribute}")
    assert not missing, f"{len(missing)} without hints: " + ", ".join(missing)


def test_the_package_is_marked_typed_and_mypy_passes():
    assert (ROOT / "drake_grasp" / "py.typed").is_file()
    result = subprocess.run([sys.executable, "-m", "mypy"], capture_output=True, text=True,
                            cwd=ROOT, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:]
