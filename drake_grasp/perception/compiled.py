"""How the estimators' loops over points are compiled (Numba), in one place.

Each kernel is compiled on its first call without the GIL, with numpy's rules for a
division by zero (inf or nan, not an exception), and its machine code cached on disk
where Numba finds a writable folder: beside the module, or ``NUMBA_CACHE_DIR``. Where it
finds none (a read-only install and home), it compiles afresh in each process.
"""

from collections.abc import Callable
from typing import Any

from numba import njit


def compiled(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` compiled with Numba, cached on disk where it can be."""
    try:
        return njit(cache=True, nogil=True, error_model="numpy")(function)
    except RuntimeError:                    # "cannot cache function ...: no locator"
        return njit(nogil=True, error_model="numpy")(function)


__all__ = ["compiled"]
