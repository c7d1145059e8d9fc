"""An independent oracle: the Barrett D-H table of barrett-hand.md with numpy matrices."""

import numpy as np

R_SIGNS = (-1, 1, 0)
J_SIGNS = (1, 1, -1)


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x=0.0, z=0.0):
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def link(alpha, a, theta, d):
    """Craig's modified D-H: RotX(alpha) TransX(a) RotZ(theta) TransZ(d)."""
    return rot_x(alpha) @ trans(x=a) @ rot_z(theta) @ trans(z=d)


def finger_frames(params, k, spread, inner, outer):
    """X_W1, X_W2, X_W3, X_W4 (tip) of finger k (0-based) at the given joint angles."""
    p, r, j = params, R_SIGNS[k], J_SIGNS[k]
    T1 = link(0.0, r * p.Aw, r * spread - j * np.pi / 2, p.Dw)
    T2 = T1 @ link(np.pi / 2, p.A1, inner + p.Phi2, 0.0)
    T3 = T2 @ link(0.0, p.A2, outer + p.Phi3, 0.0)
    T4 = T3 @ link(-np.pi / 2, p.A3, 0.0, p.D3)
    return T1, T2, T3, T4


def fingertips(params, q):
    """D-H fingertip positions (3, 3) for q = (spread, inner_1, inner_2, inner_3)."""
    return np.array([finger_frames(params, k, q[0], q[1 + k], q[1 + k] / 3)[3][:3, 3]
                     for k in range(3)])
