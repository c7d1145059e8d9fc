"""GraspSequencer alone: fixed target poses on its ports, the wrist's desired state."""

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator

from drake_grasp.policy import Phase, SequencerConfig
from drake_grasp.systems import GraspSequencer
from drake_grasp.wrist import wrist_positions


def test_the_sequencer_walks_through_the_phases_within_its_speed_limits():
    config = SequencerConfig(close_time=0.3, hold_time=0.3)
    start = RigidTransform(RollPitchYaw(np.pi, 0, 0), [0.0, 0.15, 0.45])
    target = RigidTransform(RollPitchYaw(np.pi, 0, 0.5), [0.02, 0.15, 0.22])
    pregrasp = RigidTransform(RollPitchYaw(np.pi, 0, 0.5), [0.02, 0.15, 0.30])
    sequencer = GraspSequencer(config, 0.01, start)
    context = sequencer.CreateDefaultContext()
    sequencer.X_WH_pregrasp_input.FixValue(context, pregrasp)
    sequencer.X_WH_target_input.FixValue(context, target)
    sequencer.found_input.FixValue(context, [1.0])
    np.testing.assert_allclose(sequencer.wrist_desired_state_output.Eval(context),
                               np.r_[wrist_positions(start.GetAsMatrix4()), np.zeros(6)])
    simulator = Simulator(sequencer, context)
    phases, rates = [], []
    for t in np.arange(0.0, 8.0, 0.05):
        simulator.AdvanceTo(t)
        phase = sequencer.phase(context)
        phases.append(phase)
        rates.append(sequencer.wrist_desired_state_output.Eval(context)[6:])
        assert sequencer.phase_output.Eval(context)[0] == float(phase)
        assert sequencer.latched_output.Eval(context)[0] == float(phase >= Phase.CLOSE)
    # "wait" ends at the first tick: the object is found from the start.
    assert [p for k, p in enumerate(phases) if k == 0 or p != phases[k - 1]] == [
        p for p in list(Phase)[1:] if p != Phase.TEST]          # no hold test: no test phase
    rates = np.abs(np.array(rates))
    assert rates[:, :3].max(axis=1).max() <= config.approach_speed + 1e-9
    assert rates[:, 3:].max() <= config.turn_speed * 1.01    # per joint, within the screw
    # At the end the wrist's joints put the palm at the lifted target.
    lifted = target.GetAsMatrix4().copy()
    lifted[2, 3] += config.lift_height
    q = sequencer.wrist_desired_state_output.Eval(context)[:6]
    np.testing.assert_allclose(q[:3], lifted[:3, 3], atol=0.002)
