"""The callbacks' timer: each callback's own time, without the callbacks it makes run
inside it, by name; nothing timed when none is active."""

import time

import pytest
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_grasp.systems.callbacks import CallbackTimes, timed, weak


class Slow(LeafSystem):
    """An output that takes ``seconds`` and, if given, evaluates ``upstream`` first."""

    def __init__(self, seconds: float) -> None:
        super().__init__()
        self.seconds = seconds
        self.input = self.DeclareVectorInputPort("u", 1)
        self.output = self.DeclareVectorOutputPort("y", 1, weak(self.Calc))

    def Calc(self, context, output: BasicVector) -> None:
        if self.input.HasValue(context):
            self.input.Eval(context)
        with timed("Slow's section"):
            time.sleep(self.seconds / 2)
        time.sleep(self.seconds / 2)
        output.SetFromVector([0.0])


def test_each_callback_gets_its_own_time_not_its_callees():
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    first, second = builder.AddSystem(Slow(0.02)), builder.AddSystem(Slow(0.06))
    builder.Connect(first.output, second.input)
    builder.ExportOutput(second.output, "y")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    with CallbackTimes() as times:
        diagram.GetOutputPort("y").Eval(context)
    assert times.calls["Slow.Calc"] == 2 and times.calls["Slow's section"] == 2
    # Half of each system's time in its section, the other half its own: 0.04 s of the
    # callbacks, 0.04 s of the sections, however they nest.
    calls, sections = times.seconds["Slow.Calc"], times.seconds["Slow's section"]
    assert calls >= 0.04 and sections >= 0.04        # sleep never returns early
    assert calls < 0.07 and sections < 0.07          # the callees' 0.04 s not counted twice
    diagram.GetOutputPort("y").Eval(diagram.CreateDefaultContext())     # none active
    assert times.calls["Slow.Calc"] == 2


def test_one_timer_at_a_time():
    with CallbackTimes():
        with pytest.raises(RuntimeError, match="already active"):
            with CallbackTimes():
                pass
