"""The hand's visual geometry at a configuration, as one mesh in the palm frame H: what
the cameras see of it, for fitting its pose to its pixels
(:class:`~drake_grasp.perception.HandPoseEstimator`). No pydrake here.

The links, joints and visual shapes are read from the hand's own SDFormat text
(:func:`~drake_grasp.hand.sdf.barrett_hand_sdf`), so the model is the geometry that
renders: each link's pose is its parent's, times its pose at zero angle, times its
joint's turn about the joint's axis (SDFormat 1.9: the axis in the child's frame, the
joint at the child's origin); a mimic joint takes its leader's angle times its
multiplier. Boxes become 12-triangle meshes and cylinders prisms of
:data:`CYLINDER_SIDES` sides; each shape is a convex piece of the union (the silhouette's
raster draws them one by one).
"""

import functools
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from ..hand import BarrettParams
from ..hand.sdf import ACTUATED_JOINTS, JOINT_SOURCES, barrett_hand_sdf

#: Sides of a cylinder's prism: 24 keep its outline within 0.9% of its radius. Drake's
#: renderer draws the cylinders rounder: far off, at the hand's start pose (0.45 m up, the
#: default scenario), the fit leaves 0.39 px RMS, more than a found estimate may (0.33
#: px), and the hand is found only as it comes nearer (0.22-0.29 px there). 200 sides
#: left 0.32 px at the start but made the fits of a nearer hand with curled fingers worse
#: (a third of the mask's outline unexplained), for reasons not yet understood.
CYLINDER_SIDES = 24


def _transform(pose_text: str | None) -> np.ndarray:
    """T (4x4) of an SDFormat pose "x y z roll pitch yaw" (extrinsic x-y-z)."""
    values = [float(v) for v in (pose_text or "0 0 0 0 0 0").split()]
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", values[3:]).as_matrix()
    T[:3, 3] = values[:3]
    return T


def _turn(axis: np.ndarray, angle: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(axis * angle).as_matrix()
    return T


@dataclass(frozen=True)
class _Shape:
    link: str
    kind: str                  # "box" or "cylinder"
    size: tuple[float, ...]    # box (x, y, z); cylinder (radius, length)
    T_LS: np.ndarray           # the shape's frame in its link's


@dataclass(frozen=True)
class _Link:
    name: str
    parent: str | None
    T_PL: np.ndarray           # the link in its parent at zero angle
    joint: str | None
    axis: np.ndarray | None


def _box(size: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    half = np.asarray(size) / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    # Outward winding (counter-clockwise seen from outside) of the cube's six faces.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    triangles = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return corners, np.array(triangles)


def _cylinder(radius: float, length: float, sides: int = CYLINDER_SIDES
              ) -> tuple[np.ndarray, np.ndarray]:
    angles = 2 * np.pi * np.arange(sides) / sides
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    vertices = np.concatenate([np.c_[ring, np.full(sides, -length / 2)],
                               np.c_[ring, np.full(sides, length / 2)],
                               [[0, 0, -length / 2], [0, 0, length / 2]]])
    k = np.arange(sides)
    n = (k + 1) % sides
    bottom, top = 2 * sides, 2 * sides + 1
    triangles = np.concatenate([np.stack([k, n, n + sides], 1),
                                np.stack([k, n + sides, k + sides], 1),
                                np.stack([np.full(sides, bottom), n, k], 1),
                                np.stack([np.full(sides, top), k + sides, n + sides], 1)])
    return vertices, triangles


class HandGeometry:
    """The hand's links and visual shapes, read from its SDFormat text.

    Parameters
    ----------
    params : BarrettParams
    """

    def __init__(self, params: BarrettParams = BarrettParams()) -> None:
        root = ElementTree.fromstring(barrett_hand_sdf(params))
        model = root.find("model")
        assert model is not None
        # child link → (its joint, the joint's axis); mimic joint → (leader, multiplier)
        joints: dict[str, tuple[str, np.ndarray]] = {}
        self.mimics: dict[str, tuple[str, float]] = {}
        for joint in model.findall("joint"):
            name, child = str(joint.get("name")), str(joint.findtext("child"))
            joints[child] = (name, np.array([float(v) for v in
                                             joint.findtext("axis/xyz", "0 0 1").split()]))
            mimic = joint.find("{http://drake.mit.edu}mimic")
            if mimic is not None:
                self.mimics[name] = (str(mimic.get("joint")), float(mimic.get("multiplier", 1)))
        self.links: list[_Link] = []
        self.shapes: list[_Shape] = []
        for link in model.findall("link"):
            name = str(link.get("name"))
            pose = link.find("pose")                  # relative to its parent link
            joint_name, axis = joints.get(name, (None, None))
            self.links.append(_Link(name, None if pose is None else pose.get("relative_to"),
                                    _transform(None if pose is None else pose.text),
                                    joint_name, axis))
            for visual in link.findall("visual"):
                box = visual.findtext("geometry/box/size")
                size: tuple[float, ...]
                if box is not None:
                    kind, size = "box", tuple(float(v) for v in box.split())
                else:
                    kind = "cylinder"
                    size = (float(visual.findtext("geometry/cylinder/radius", "0")),
                            float(visual.findtext("geometry/cylinder/length", "0")))
                self.shapes.append(_Shape(name, kind, size, _transform(visual.findtext("pose"))))
        meshes = [_box(s.size) if s.kind == "box" else _cylinder(s.size[0], s.size[1])
                  for s in self.shapes]
        self._local = [vertices for vertices, _ in meshes]
        offsets = np.cumsum([0] + [len(v) for v in self._local])
        #: The triangles (T, 3) of the whole mesh, and each shape's vertex indices.
        self.triangles = np.concatenate([t + o for (_, t), o in zip(meshes, offsets)])
        self.pieces = [np.arange(a, b) for a, b in zip(offsets[:-1], offsets[1:])]

    def joint_angles(self, joints: ArrayLike) -> dict[str, float]:
        """Every joint's angle for the decoupled configuration ``joints`` (7,): spread,
        inner 1-3, outer 1-3 (:data:`~drake_grasp.hand.model.ACTUATED_JOINTS`)."""
        joints = np.asarray(joints, dtype=float)
        if joints.shape != (7,):
            raise ValueError(f"joints must be the 7 angles {ACTUATED_JOINTS}; got shape "
                             f"{joints.shape}")
        angles = {name: float(joints[k]) for name, k in JOINT_SOURCES.items()}
        for name, (leader, multiplier) in self.mimics.items():
            angles[name] = multiplier * angles[leader]
        return angles

    def link_poses(self, joints: ArrayLike) -> dict[str, np.ndarray]:
        """T_HL (4x4) of every link at ``joints`` (7,); the palm's is the identity."""
        angles = self.joint_angles(joints)
        poses: dict[str, np.ndarray] = {}
        for link in self.links:                   # an SDF lists parents before children
            if link.parent is None:
                poses[link.name] = link.T_PL
                continue
            assert link.joint is not None and link.axis is not None
            poses[link.name] = (poses[link.parent] @ link.T_PL
                                @ _turn(link.axis, angles[link.joint]))
        return poses

    def vertices(self, joints: ArrayLike) -> np.ndarray:
        """The mesh's vertices (V, 3) in H at ``joints`` (7,) (with :attr:`triangles` and
        :attr:`pieces`)."""
        poses = self.link_poses(joints)
        placed = []
        for shape, local in zip(self.shapes, self._local):
            T = poses[shape.link] @ shape.T_LS
            placed.append(local @ T[:3, :3].T + T[:3, 3])
        return np.concatenate(placed)


@functools.lru_cache(maxsize=4)
def hand_geometry(params: BarrettParams = BarrettParams()) -> HandGeometry:
    """The :class:`HandGeometry` of ``params`` (built once)."""
    return HandGeometry(params)


__all__ = ["HandGeometry", "hand_geometry", "CYLINDER_SIDES"]
