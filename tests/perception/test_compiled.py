"""How the loops over points are compiled: cached where Numba can, and not otherwise."""

import numpy as np

from drake_grasp.perception.compiled import compiled


def test_a_function_numba_cannot_cache_is_still_compiled():
    """A function with no file to cache beside (here, defined from a string: as with no
    writable folder, Numba finds no cache locator) is compiled without the cache, and a
    division by zero gives inf as numpy's does, not an error."""
    namespace: dict = {}
    exec("def ratio(a, b):\n    return a / b\n", namespace)
    ratio = compiled(namespace["ratio"])
    assert ratio(1.0, 4.0) == 0.25 and np.isinf(ratio(1.0, 0.0))
