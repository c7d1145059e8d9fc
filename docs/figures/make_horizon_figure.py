"""Write out/horizon.html: the default scenario in Meshcat part way through the approach
after the object was moved (the paper's fig. 17 move), with the servo's planned horizon
drawn at the fingertips (green tubes to where each is planned to be in 0.1 s). docs/figures/horizon_meshcat.png is its
screenshot:

    .venv/bin/python docs/figures/make_horizon_figure.py
    chromium --headless=new --no-sandbox --enable-unsafe-swiftshader \\
        --use-angle=swiftshader --window-size=1200,800 --virtual-time-budget=5000 \\
        --screenshot=docs/figures/horizon_meshcat.png out/horizon.html
"""

from pathlib import Path

from pydrake.geometry import StartMeshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_grasp.closed_loop import build_closed_loop, release, set_initial_state
from drake_grasp.config import load_scenario
from drake_grasp.run import _move_object

OUTPUT = Path("out/horizon.html")
#: The move (dx, dy in m, dyaw in rad) at 1 s, and when the picture is taken (s).
MOVE, AT = (0.04, 0.02, 0.5), 1.2


def main():
    meshcat = StartMeshcat()
    scenario = load_scenario("default", text="lookup: {palm_first: false}")
    loop = build_closed_loop(scenario, meshcat)
    context = loop.diagram.CreateDefaultContext()
    set_initial_state(loop, context, scenario)
    simulator = Simulator(loop.diagram, context)
    ApplySimulatorConfig(scenario.simulator, simulator)
    simulator.AdvanceTo(1.0)
    _move_object(loop, loop.parts.plant.GetMyContextFromRoot(context), list(MOVE))
    simulator.AdvanceTo(AT)
    palm = loop.parts.plant.EvalBodyPoseInWorld(loop.parts.plant.GetMyContextFromRoot(context),
                                                loop.parts.palm).translation()
    meshcat.SetCameraPose(palm + [0.16, -0.2, 0.02], palm + [0.0, 0.0, -0.08])
    OUTPUT.parent.mkdir(parents=True, exist_ok=True)
    OUTPUT.write_text(meshcat.StaticHtml())
    phase = loop.control.sequencer.phase(loop.control.sequencer.GetMyContextFromRoot(context))
    print(f"wrote {OUTPUT} at t = {AT} s, in the {phase.label} phase")
    release(loop)


if __name__ == "__main__":
    main()
