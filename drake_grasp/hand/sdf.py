"""The hand's SDFormat model, generated from :class:`BarrettParams` (no pydrake here).

Each link's frame is the Barrett D-H frame of its joint (barrett-hand.md) at zero joint
angle, so the joint turns about the link's z axis: knuckle_k (F1, F2) is frame 1,
inner_link_k frame 2, outer_link_k frame 3, and ``finger_k_tip`` (on outer_link_k) is
the D-H tip
frame 4, whose origin is the CGA fingertip point and whose z axis is the outward normal
of the pad. The palm link's frame is H (the paper's W). ``models/sdf/barrett_hand.sdf`` is this
module's output for the default parameters; regenerate it with
``python -m drake_grasp.hand.sdf``.

Contact (documented in docs/conventions.md): the finger pads and the palm plate are
compliant hydroelastic boxes (rubber: modulus 5 MPa, μ = 1.0; palm plate 10 MPa,
μ = 0.8); the links' bodies use point contact with μ = 0.5. The palm and knuckles never
collide with each other (they touch by design); fingers can collide with each other and
with the palm, and Drake filters every parent-child pair.
"""

from pathlib import Path

import numpy as np

from .params import DIRECTION_SIGNS, SPREAD_SIGNS, BarrettParams

#: Masses (kg) from barrett-hand.md: about 1.2 kg in all.
PALM_MASS, KNUCKLE_MASS, INNER_MASS, OUTER_MASS = 0.60, 0.14, 0.06, 0.04
#: Palm centre of mass (m, in H) and inertia about it (kg m²): Ixx, Iyy, Izz, Iyz.
PALM_COM = (0.0, -0.0045, 0.037)
PALM_INERTIA = (7.0e-4, 5.0e-4, 6.2e-4, -6.4e-5)
#: Joint effort limits (N m: the hand's ±1 N m joint torque) and speed limits (rad/s).
SPREAD_EFFORT, INNER_EFFORT, OUTER_EFFORT, JOINT_SPEED = 1.0, 1.0, 1.0, 2.0
#: PD gains of the actuated joints: (p [N m/rad], d [N m s/rad]).
SPREAD_GAINS, INNER_GAINS, OUTER_GAINS = (20.0, 0.5), (20.0, 0.1), (20.0, 0.1)
#: Contact: (hydroelastic modulus [Pa] or None for point contact, mu_dynamic).
PAD_CONTACT, PALM_CONTACT, LINK_CONTACT = (5.0e6, 1.0), (1.0e7, 0.8), (None, 0.5)
#: Contact dissipation of the hand: SAP's time scale (s), and Hunt-Crossley's (s/m) for
#: the 'lagged' and 'similar' approximations.
RELAXATION_TIME, HUNT_CROSSLEY = 0.1, 1.0

#: The actuated joints, in the order of a decoupled configuration (spread, inner_1..3,
#: outer_1..3); the first four are those of a configuration q.
ACTUATED_JOINTS = ("spread_1", "inner_1", "inner_2", "inner_3", "outer_1", "outer_2", "outer_3")
#: Which entry of a decoupled configuration sets each joint of the hand (spread_2 mimics
#: spread_1).
JOINT_SOURCES = {"spread_2": 0, **{name: k for k, name in enumerate(ACTUATED_JOINTS)}}

_GREY, _DARK, _PAD = "0.75 0.76 0.78 1", "0.25 0.25 0.28 1", "0.1 0.1 0.1 1"


def _rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _dh(alpha, a, theta, d):
    """Craig's modified D-H transform RotX(α) TransX(a) RotZ(θ) TransZ(d)."""
    tx, tz = np.eye(4), np.eye(4)
    tx[0, 3], tz[2, 3] = a, d
    return _rot_x(alpha) @ tx @ _rot_z(theta) @ tz


def _num(v):
    """Shortest text that reads back as the same float (tiny values as 0)."""
    v = float(v)
    return "0" if abs(v) < 1e-15 else repr(v)


def _pose(T):
    """SDFormat pose text "x y z roll pitch yaw" of a 4x4 transform."""
    R = T[:3, :3]
    pitch = np.arcsin(-np.clip(R[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) > 1e-9:
        roll, yaw = np.arctan2(R[2, 1], R[2, 2]), np.arctan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: put all of the rotation about z into yaw
        roll, yaw = 0.0, np.arctan2(-R[0, 1], R[1, 1])
    return " ".join(_num(v) for v in [*T[:3, 3], roll, pitch, yaw])


def _box_inertia(mass, size):
    x, y, z = size
    return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12,
            mass * (x * x + y * y) / 12)


def _inertial(mass, com, inertia):
    ixx, iyy, izz, *iyz = inertia
    iyz = iyz[0] if iyz else 0.0
    return f"""    <inertial>
      <pose>{_num(com[0])} {_num(com[1])} {_num(com[2])} 0 0 0</pose>
      <mass>{mass}</mass>
      <inertia><ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz>
        <ixy>0</ixy><ixz>0</ixz><iyz>{iyz:.6g}</iyz></inertia>
    </inertial>
"""


def _shape(kind, size):
    if kind == "box":
        return f"<box><size>{_num(size[0])} {_num(size[1])} {_num(size[2])}</size></box>"
    radius, length = size
    return f"<cylinder><radius>{_num(radius)}</radius><length>{_num(length)}</length></cylinder>"


def _geometry(name, kind, size, center, color, contact):
    modulus, mu = contact
    hydro = "" if modulus is None else (
        "        <drake:compliant_hydroelastic/>\n"
        f"        <drake:hydroelastic_modulus>{modulus:g}</drake:hydroelastic_modulus>\n")
    if modulus is not None and kind == "cylinder":
        hydro += f"        <drake:mesh_resolution_hint>{_num(size[0] / 2)}</drake:mesh_resolution_hint>\n"
    pose = f"{_num(center[0])} {_num(center[1])} {_num(center[2])} 0 0 0"
    return f"""    <visual name="{name}_visual">
      <pose>{pose}</pose>
      <geometry>{_shape(kind, size)}</geometry>
      <material><diffuse>{color}</diffuse></material>
    </visual>
    <collision name="{name}_collision">
      <pose>{pose}</pose>
      <geometry>{_shape(kind, size)}</geometry>
      <drake:proximity_properties>
{hydro}        <drake:mu_dynamic>{mu}</drake:mu_dynamic>
        <drake:relaxation_time>{RELAXATION_TIME}</drake:relaxation_time>
        <drake:hunt_crossley_dissipation>{HUNT_CROSSLEY}</drake:hunt_crossley_dissipation>
      </drake:proximity_properties>
    </collision>
"""


def _visual(name, radius, length, center, color):
    """A visual-only cylinder about the link's z axis (a joint's rounded housing)."""
    return f"""    <visual name="{name}_visual">
      <pose>{_num(center[0])} {_num(center[1])} {_num(center[2])} 0 0 0</pose>
      <geometry>{_shape("cylinder", (radius, length))}</geometry>
      <material><diffuse>{color}</diffuse></material>
    </visual>
"""


def _link(name, parent, T_parent_link, mass_block, shapes, housings=()):
    body = "".join(_geometry(f"{name}_{part}", *spec) for part, spec in shapes)
    body += "".join(_visual(f"{name}_{part}", *spec) for part, spec in housings)
    return f"""  <link name="{name}">
    <pose relative_to="{parent}">{_pose(T_parent_link)}</pose>
{mass_block}{body}  </link>
"""


def _joint(name, parent, child, axis, limits, effort, gains=None, mimic=None):
    gains_text = "" if gains is None else (
        f'    <drake:controller_gains p="{gains[0]}" d="{gains[1]}"/>\n')
    mimic_text = "" if mimic is None else (
        f'    <drake:mimic joint="{mimic[0]}" multiplier="{_num(mimic[1])}" offset="0"/>\n')
    return f"""  <joint name="{name}" type="revolute">
    <parent>{parent}</parent>
    <child>{child}</child>
    <axis>
      <xyz>{axis[0]} {axis[1]} {axis[2]}</xyz>
      <limit><lower>{_num(limits[0])}</lower><upper>{_num(limits[1])}</upper>
        <effort>{effort}</effort><velocity>{JOINT_SPEED}</velocity></limit>
    </axis>
{gains_text}{mimic_text}  </joint>
"""


def _finger_link_shapes(p, length, start, pad_start):
    """Body and pad boxes of a finger link in its D-H frame (x along the link, y to
    the inner side, z along the joint axis); the pad's surface is at y = D3."""
    body_top = p.D3 - p.pad_thickness
    body_bottom = -body_top
    body = ((length, body_top - body_bottom, p.finger_width),
            (start + length / 2, (body_top + body_bottom) / 2, 0.0))
    pad_length = length - (pad_start - start)
    pad = ((pad_length, p.pad_thickness, p.finger_width),
           (pad_start + pad_length / 2, body_top + p.pad_thickness / 2, 0.0))
    return body, pad


def finger_link_extents(
        params: BarrettParams = BarrettParams(),
) -> dict[str, tuple[tuple[float, float], tuple[float, float], tuple[float, float]]]:
    """The extents of each finger link's collision boxes (body and pad together) in its
    D-H frame: {"inner" | "outer": ((x0, x1), (y0, y1), (z0, z1))}, metres. y runs to the
    pad's surface at D3 on the inner side. The outer link's box ends at x = A3, where its
    rounded tip (a cylinder of radius D3 about the link's z axis) takes over."""
    p = params
    extents = {}
    for name, (length, start) in (("inner", (p.A2, 0.0)), ("outer", (1.12 * p.A3, -0.12 * p.A3))):
        extents[name] = ((start, start + length), (-(p.D3 - p.pad_thickness), p.D3),
                         (-p.finger_width / 2, p.finger_width / 2))
    return extents


def knuckle_size(params: BarrettParams = BarrettParams()) -> tuple[float, float, float]:
    """The collision box of the knuckles of F1 and F2 (m): its length from the spread axis
    towards the inner joint, its width across, its height down from the spread joint's
    plane (z_H = Dw)."""
    return (0.76 * params.A1, params.finger_width, 2 * params.D3)


def barrett_hand_sdf(params: BarrettParams = BarrettParams()) -> str:
    """The SDFormat text of the hand for ``params``.

    Links: palm (frame H), knuckle_1 and knuckle_2, inner_link_k and outer_link_k
    (k = 1, 2, 3);
    frames finger_k_tip and palm_surface. Joints: spread_1 (actuated) and spread_2
    (mimics spread_1, mirrored by its axis), inner_k and outer_k (actuated, driven
    together by :class:`drake_grasp.systems.TorqueSwitch`). Seven actuators, with PD
    gains.
    """
    p = params
    parts = []
    members = ["palm"]   # the self-collision filter: palm and knuckles
    palm_top = p.palm_top
    plate = p.palm_plate_size
    cylinder_length = palm_top - plate[2]
    parts.append(f"""  <link name="palm">
{_inertial(PALM_MASS, PALM_COM, PALM_INERTIA)}{_geometry("palm_body", "cylinder",
          (p.palm_radius, cylinder_length), (0, 0, cylinder_length / 2), _DARK, LINK_CONTACT)}{
    _geometry("palm_plate", "box", plate, (0, 0, palm_top - plate[2] / 2), _DARK, PALM_CONTACT)}  </link>
  <frame name="palm_surface" attached_to="palm">
    <pose>0 0 {_num(palm_top)} 0 0 0</pose>
  </frame>
""")
    for k in range(3):
        n, r, j = k + 1, SPREAD_SIGNS[k], DIRECTION_SIGNS[k]
        T_W1 = _dh(0.0, r * p.Aw, -j * np.pi / 2, p.Dw)
        T_12 = _dh(np.pi / 2, p.A1, p.Phi2, 0.0)
        T_23 = _dh(0.0, p.A2, p.Phi3, 0.0)
        T_34 = _dh(-np.pi / 2, p.A3, 0.0, p.D3)
        if r != 0:
            knuckle = f"knuckle_{n}"
            size = knuckle_size(p)
            center = (size[0] / 2, 0.0, -p.D3)
            parts.append(_link(knuckle, "palm", T_W1, _inertial(
                KNUCKLE_MASS, center, _box_inertia(KNUCKLE_MASS, size)),
                [("body", ("box", size, center, _GREY, LINK_CONTACT))],
                [("pivot", (p.finger_width / 2, size[2], (0.0, 0.0, -p.D3), _GREY))]))
            members.append(knuckle)
            inner_parent, T_parent_inner = knuckle, T_12
        else:
            inner_parent, T_parent_inner = "palm", T_W1 @ T_12
        # Link bodies and pads as fractions of the link lengths (the defaults give the
        # real hand's outer link: its pad from 20 mm to the tip, then the rounded tip of
        # radius D3, 65.5 mm in all).
        extents = finger_link_extents(p)
        inner_body, inner_pad = _finger_link_shapes(p, p.A2, extents["inner"][0][0], 0.2 * p.A2)
        outer_body, outer_pad = _finger_link_shapes(
            p, np.ptp(extents["outer"][0]), extents["outer"][0][0], 0.4 * p.A3)
        rounded_tip = ("tip", ("cylinder", (p.D3, p.finger_width), (p.A3, 0.0, 0.0), _PAD,
                               PAD_CONTACT))
        # Each link's joint end is rounded, as the BH8's are: a housing about the joint's
        # axis as thick as the link's body (visual only).
        housing = [("joint", (p.D3 - p.pad_thickness, p.finger_width, (0.0, 0.0, 0.0), _GREY))]
        for link, parent, X, mass, body, pad, extra in (
            (f"inner_link_{n}", inner_parent, T_parent_inner, INNER_MASS, inner_body, inner_pad,
             []),
            (f"outer_link_{n}", f"inner_link_{n}", T_23, OUTER_MASS, outer_body, outer_pad,
             [rounded_tip]),
        ):
            parts.append(_link(link, parent, X, _inertial(mass, body[1], _box_inertia(
                mass, body[0])), [("body", ("box", *body, _GREY, LINK_CONTACT)),
                                  ("pad", ("box", *pad, _PAD, PAD_CONTACT))] + extra, housing))
        parts.append(f"""  <frame name="finger_{n}_tip" attached_to="outer_link_{n}">
    <pose relative_to="outer_link_{n}">{_pose(T_34)}</pose>
  </frame>
""")
    joints = [
        _joint("spread_1", "palm", "knuckle_1", (0, 0, SPREAD_SIGNS[0]), p.spread_range,
               SPREAD_EFFORT, gains=SPREAD_GAINS),
        _joint("spread_2", "palm", "knuckle_2", (0, 0, SPREAD_SIGNS[1]), p.spread_range, 0,
               mimic=("spread_1", 1.0)),
    ]
    for k in range(3):
        n = k + 1
        parent = f"knuckle_{n}" if SPREAD_SIGNS[k] else "palm"
        joints.append(_joint(f"inner_{n}", parent, f"inner_link_{n}", (0, 0, 1),
                             p.inner_range, INNER_EFFORT, gains=INNER_GAINS))
        joints.append(_joint(f"outer_{n}", f"inner_link_{n}", f"outer_link_{n}", (0, 0, 1),
                             p.outer_range, OUTER_EFFORT, gains=OUTER_GAINS))
    member_text = "".join(f"      <drake:member>{m}</drake:member>\n" for m in members)
    return f"""<?xml version="1.0"?>
<!-- Generated by drake_grasp.hand.sdf from {params!r}.
     Do not edit: run `python -m drake_grasp.hand.sdf` to regenerate. -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
<model name="barrett_hand">
{"".join(parts)}{"".join(joints)}  <drake:collision_filter_group name="palm_and_knuckles">
{member_text}    <drake:ignored_collision_filter_group>palm_and_knuckles</drake:ignored_collision_filter_group>
  </drake:collision_filter_group>
</model>
</sdf>
"""


#: Where the default model lives in a source checkout.
DEFAULT_SDF = Path(__file__).resolve().parents[2] / "models" / "sdf" / "barrett_hand.sdf"


def main() -> None:
    """Regenerate models/sdf/barrett_hand.sdf for the default parameters."""
    DEFAULT_SDF.write_text(barrett_hand_sdf())
    print(f"wrote {DEFAULT_SDF}")


if __name__ == "__main__":
    main()
