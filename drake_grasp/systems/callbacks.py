"""Callbacks for a LeafSystem's Declare* calls that do not keep the system alive.

pydrake stores each callback in the C++ system it declares; a bound method there holds
its Python system, a cycle through C++ that Python's collector cannot see, so a diagram
of Python systems is never freed (Drake issues 22515, 23930, 24162; measured here: 15 MiB
kept per closed-loop run). The diagram already keeps its systems alive; their callbacks
need only a weak reference to them.
"""

import weakref
from collections.abc import Callable
from typing import Any


def weak(method: Callable[..., Any]) -> Callable[..., Any]:
    """``method`` (a bound method of a LeafSystem) as a callback that holds its system
    by a weak reference.

    Raises
    ------
    ReferenceError
        If called after the system is gone (Drake never does: a system outlives its
        callbacks).
    """
    reference = weakref.WeakMethod(method)
    name = method.__qualname__                # the closure must not hold ``method``

    def callback(*args: Any) -> Any:
        bound = reference()
        if bound is None:
            raise ReferenceError(f"{name} called after its system was freed")
        return bound(*args)

    callback.__name__ = method.__name__
    callback.__qualname__ = name
    return callback


__all__ = ["weak"]
