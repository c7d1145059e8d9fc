"""Draw docs/figures/hand_frames.png: the hand's frames and joint sign conventions.

Drawn from the CGA model (drake_grasp.hand.BarrettKinematics), so the picture is the
code's own convention. Run: .venv/bin/python docs/figures/make_hand_figure.py
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_grasp.hand import BarrettKinematics  # noqa: E402

OUTPUT = Path(__file__).with_name("hand_frames.png")
COLORS = ("tab:red", "tab:green", "tab:blue")


def finger_polyline(hand, k):
    return np.vstack([hand.axes[k, 0].point * [1, 1, 0] + [0, 0, hand.joint_points[k, 0, 2]],
                      hand.joint_points[k], hand.fingertips[k]])


def main():
    kinematics = BarrettKinematics()
    p = kinematics.params
    figure, (top, side) = plt.subplots(1, 2, figsize=(12, 5.6))

    # Top view: spread 0 (solid) and 60° (dashed); W's x and y; spread senses.
    for q, style in ((np.zeros(4), "-"), (np.array([np.radians(60), 0, 0, 0]), "--")):
        hand = kinematics.forward(q)
        for k in range(3):
            line = finger_polyline(hand, k)
            top.plot(line[:, 0], line[:, 1], style, color=COLORS[k], lw=2,
                     label=f"F{k + 1}" if style == "-" else None)
            top.plot(*hand.fingertips[k, :2], "o", color=COLORS[k])
    top.add_patch(plt.Circle((0, 0), p.palm_radius, fill=False, color="grey"))
    top.arrow(0, 0, 0.05, 0, head_width=0.005, color="k")
    top.arrow(0, 0, 0, 0.05, head_width=0.005, color="k")
    top.text(0.053, -0.008, "x_W")
    top.text(-0.012, 0.055, "y_W")
    top.text(0.004, 0.012, "z_W out of the page", fontsize=8)
    for k, sign in ((0, -1), (1, 1)):
        top.annotate("", xy=(sign * 0.045, -0.03), xytext=(sign * p.Aw, -0.06),
                     arrowprops=dict(arrowstyle="->", color=COLORS[k],
                                     connectionstyle=f"arc3,rad={0.4 * sign}"))
    top.text(-0.145, -0.172, "spread > 0 swings F1 and F2 outwards, mirrored\n"
             "(F1 turns about -z_W, F2 about +z_W; dashed: spread 60°)", fontsize=9)
    top.set_title("Top view (palm frame W)")
    top.set_aspect("equal")
    top.set_xlim(-0.15, 0.15)
    top.set_ylim(-0.18, 0.18)
    top.legend(loc="upper right")
    top.grid(alpha=0.3)

    # Side view of F3 in the y-z plane: home pose and closed, with the tip offset D3.
    for q, style, label in ((np.zeros(4), "-", "q = 0 (home: Φ2 = 2.46°, Φ3 = 50°)"),
                            (np.array([0, 0, 0, np.radians(70)]), "--", "inner_3 = 70°")):
        hand = kinematics.forward(q)
        line = finger_polyline(hand, 2)
        side.plot(line[:, 1], line[:, 2], style, color=COLORS[2], lw=2, label=label)
        side.plot(*hand.joint_points[2, :, 1:].T, "s", color="k", ms=4)
        side.plot(*hand.fingertips[2, 1:], "o", color="tab:orange", ms=7)
    home = kinematics.forward(np.zeros(4))
    x1, x2, x3 = home.joint_points[2]
    tip = home.fingertips[2]
    for point, name in ((x1, "x1 (inner axis)"), (x2, "x2 (outer axis)"), (x3, "x3")):
        side.annotate(name, point[1:], xytext=(5, -12), textcoords="offset points", fontsize=8)
    side.annotate("fingertip = x3 + D3 across the pad\n(frame finger_3_tip, z out of pad)",
                  tip[1:], xytext=(10, 40), textcoords="offset points", fontsize=8,
                  arrowprops=dict(arrowstyle="->"))
    side.axhline(p.Dw - p.palm_depth, color="grey", lw=1)
    side.text(0.003, p.Dw - p.palm_depth - 0.008, "palm surface", fontsize=8, color="grey")
    side.text(0.0, 0.03, "positive inner/outer angles close the finger towards +z_W;\n"
              "outer = inner / 3 (coupled); axes along +x_W for F3, -x_W for F1, F2",
              fontsize=9)
    side.set_title("Side view of F3 (y-z plane of W)")
    side.set_xlabel("y_W (m)")
    side.set_ylabel("z_W (m)")
    side.set_aspect("equal")
    side.set_xlim(-0.02, 0.2)
    side.set_ylim(0.0, 0.2)
    side.legend(loc="upper right", fontsize=8)
    side.grid(alpha=0.3)

    figure.tight_layout()
    figure.savefig(OUTPUT, dpi=110)
    print(f"wrote {OUTPUT}")


if __name__ == "__main__":
    main()
