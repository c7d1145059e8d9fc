"""A user's own surface by reference: ``"package.module:callable"`` or
``"path/to/file.py:callable"``, a callable that returns a :class:`ParametricSurface`
(usually made with :func:`~drake_grasp.objects.from_function`)."""

import hashlib
import importlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from .surface import ParametricSurface


def _import(module_name: str) -> ModuleType:
    """The module "package.module" (the current folder on the import path while it is
    imported, as for ``python -m``) or "path/to/file.py" (loaded once per path)."""
    if module_name.endswith(".py"):
        path = Path(module_name).expanduser().resolve()
        if not path.is_file():
            raise ValueError(f"no file {path}")
        key = f"drake_grasp_user_{hashlib.sha1(str(path).encode()).hexdigest()[:12]}"
        if key not in sys.modules:
            spec = importlib.util.spec_from_file_location(key, path)
            if spec is None or spec.loader is None:
                raise ValueError(f"{path} is not a Python module")
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            sys.modules[key] = module
        return sys.modules[key]
    here = str(Path.cwd())
    added = here not in sys.path and "" not in sys.path
    if added:
        sys.path.insert(0, here)
    try:
        return importlib.import_module(module_name)
    finally:
        if added:
            sys.path.remove(here)


def import_surface(reference: str, arguments: dict[str, float] | None = None
                   ) -> ParametricSurface:
    """The surface that the callable ``reference`` ("module:name" or "file.py:name")
    returns when called with the keyword ``arguments``.

    Raises
    ------
    ValueError
        One line: the module does not import, has no such callable, the call fails, or
        it returns something other than a ParametricSurface.
    """
    arguments = dict(arguments or {})
    module_name, _, name = reference.rpartition(":")
    if not module_name or not name:
        raise ValueError(f"must read 'module:callable' or 'file.py:callable'; got "
                         f"{reference!r}")
    try:
        module = _import(module_name)
    except ValueError:
        raise
    except Exception as error:                  # the user's module failed to import
        raise ValueError(f"cannot import {module_name!r}: {type(error).__name__}: "
                         f"{error}") from None
    function = getattr(module, name, None)
    if not callable(function):
        raise ValueError(f"{module_name!r} has no callable {name!r}")
    try:
        surface = function(**arguments)
    except Exception as error:
        raise ValueError(f"{reference}({', '.join(arguments)}) failed: "
                         f"{type(error).__name__}: {error}") from None
    if not isinstance(surface, ParametricSurface):
        raise ValueError(f"{reference} must return a ParametricSurface "
                         f"(drake_grasp.objects.from_function); got {type(surface).__name__}")
    return surface


__all__ = ["import_surface"]
