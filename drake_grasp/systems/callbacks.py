"""Callbacks for a LeafSystem's Declare* calls that do not keep the system alive, and
that can be timed.

pydrake stores each callback in the C++ system it declares; a bound method there holds
its Python system, a cycle through C++ that Python's collector cannot see, so a diagram
of Python systems is never freed (Drake issues 22515, 23930, 24162; measured here: 15 MiB
kept per closed-loop run). The diagram already keeps its systems alive; their callbacks
need only a weak reference to them.

While a :class:`CallbackTimes` is active, every such callback (and every
:func:`timed` section, such as a camera's render) adds its own wall time to it: its time
less that of the callbacks and sections it runs inside it (an input port's Eval that
makes another system compute). What is left of a simulation's wall time is Drake's own
C++: the plant, its contact, the framework.
"""

import contextlib
import time
import weakref
from collections import defaultdict
from collections.abc import Callable, Iterator
from typing import Any


class CallbackTimes:
    """The wall time (s) and calls of each callback and section while active, by name
    (a callback's is its method's qualified name, ``"CgaPoseEstimator.Estimate"``).

    Examples
    --------
    >>> with CallbackTimes() as times:
    ...     with timed("work"):
    ...         pass
    >>> times.calls["work"]
    1
    """

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self._inner: list[float] = []

    def __enter__(self) -> "CallbackTimes":
        global _ACTIVE
        if _ACTIVE is not None:
            raise RuntimeError("a CallbackTimes is already active")
        _ACTIVE = self
        return self

    def __exit__(self, *exc: object) -> None:
        global _ACTIVE
        _ACTIVE = None

    def begin(self) -> float:
        """Open a timed span (its start)."""
        self._inner.append(0.0)
        return time.perf_counter()

    def end(self, name: str, start: float) -> None:
        """Close the span opened at ``start``: its time less that of the spans inside it
        goes to ``name``, all of it to the span around it."""
        elapsed = time.perf_counter() - start
        self.seconds[name] += elapsed - self._inner.pop()
        self.calls[name] += 1
        if self._inner:
            self._inner[-1] += elapsed


_ACTIVE: CallbackTimes | None = None


@contextlib.contextmanager
def timed(name: str) -> Iterator[None]:
    """A section whose own time the active :class:`CallbackTimes` adds to ``name``
    (nothing when none is active)."""
    times = _ACTIVE
    if times is None:
        yield
        return
    start = times.begin()
    try:
        yield
    finally:
        times.end(name, start)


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
        if _ACTIVE is None:
            return bound(*args)
        with timed(name):
            return bound(*args)

    callback.__name__ = method.__name__
    callback.__qualname__ = name
    return callback


__all__ = ["weak", "CallbackTimes", "timed"]
