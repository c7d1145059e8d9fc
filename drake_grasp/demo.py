"""A short, real demonstration of the algebra: a finger-like chain of motors (eq. 20).

A finger with a spread joint and two flexion joints, laid out like one finger of the
Barrett hand in its extended pose (eqs. 21-26), is closed by joint motors built on CGA
lines (eqs. 18-19). The fingertip from the CGA chain is checked against the same chain
written with numpy rotation matrices (Rodrigues' formula).
"""

import sys
from collections.abc import Sequence

import numpy as np

from .cga import down, line, motor, normalize_motor, sandwich, up

# Extended-finger layout in metres (the Barrett numbers of barrett-hand.md).
AW, A1, A2, A3, DW = 0.025, 0.050, 0.070, 0.050, 0.084


def _rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def _rotation_about(point: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _rodrigues(axis, angle)
    T[:3, 3] = point - T[:3, :3] @ point
    return T


def finger_chain(q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint points, axes, and the fingertip of the extended finger at angles q (3,).

    Returns
    -------
    cga_tip, matrix_tip : (3,) arrays
        The fingertip from the CGA chain M1 M2 M3 x3 M̃3 M̃2 M̃1, and from 4x4 matrices.
    """
    x1 = np.array([AW, A1, DW])
    x2 = x1 + [0, A2, 0]
    x3 = x2 + [0, A3, 0]
    joints = [(np.array([AW, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])),
              (x1, np.array([1.0, 0.0, 0.0])),
              (x2, np.array([1.0, 0.0, 0.0]))]
    motors = [motor(line(p, a), angle) for (p, a), angle in zip(joints, q)]
    chain = normalize_motor(motors[0] * motors[1] * motors[2])
    cga_tip = down(sandwich(chain, up(x3)))
    T = np.eye(4)
    for (p, a), angle in zip(joints, q):
        T = T @ _rotation_about(p, a, angle)
    return cga_tip, T[:3, :3] @ x3 + T[:3, 3]


def main() -> int:
    """Print the fingertip for a few joint angles, CGA beside the matrix oracle."""
    print("drake-grasp: CGA G(4,1) demo - a finger-like chain of motors (eq. 20)")
    print("joint angles (deg)         fingertip from CGA motors (mm)   |error| vs matrices")
    worst = 0.0
    for q_deg in ([0, 0, 0], [0, 30, 10], [45, 60, 20], [-20, 120, 40], [90, 140, 47]):
        cga_tip, matrix_tip = finger_chain(np.radians(q_deg))
        error = np.linalg.norm(cga_tip - matrix_tip)
        worst = max(worst, float(error))
        angles = " ".join(f"{a:5.0f}" for a in q_deg)
        tip = " ".join(f"{1000 * c:8.3f}" for c in cga_tip)
        print(f"  {angles}           {tip}         {error:.1e} m")
    verdict = "agree" if worst < 1e-12 else "DISAGREE"
    print(f"CGA chain and rotation matrices {verdict}: worst difference {worst:.1e} m")
    return 0 if worst < 1e-12 else 1


if __name__ == "__main__":
    sys.exit(main())
