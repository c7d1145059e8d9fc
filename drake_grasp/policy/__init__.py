"""The pure decisions of the closed loop (sec. 9), with no pydrake: which target to take
and the hand pose error ε (:mod:`.target_choice`), the phases of a grasp
(:mod:`.phases`), and the finger law of eq. 59 (:mod:`.finger_law`). The systems in
:mod:`drake_grasp.systems` declare ports and make one call each into these."""

from .finger_law import FingerConfig, FingerLaw
from .phases import GraspPhases, Mover, Phase, SequencerConfig, SequencerState, screw_step
from .target_choice import LookupConfig, TargetChoice, TargetChooser, hand_pose_error

__all__ = ["TargetChooser", "TargetChoice", "LookupConfig", "hand_pose_error", "Phase",
           "GraspPhases", "Mover", "SequencerConfig", "SequencerState", "screw_step", "FingerLaw",
           "FingerConfig"]
