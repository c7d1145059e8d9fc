"""Conformal geometric algebra G(4,1): sections 2-4 of the paper (eqs. 1-20).

Pure numpy; this package never imports pydrake. Every function is batched: leading
axes broadcast. Conventions (signs, blade order, duals) are in docs/conventions.md.
"""

from .entities import (
    Circle,
    Line,
    Plane,
    PointPair,
    Sphere,
    circle_through,
    intersect_line_plane,
    intersect_line_sphere,
    intersect_planes,
    line,
    line_through,
    plane,
    plane_through,
    point_pair,
    sphere,
    sphere_through,
)
from .multivector import E, I_c, I_e, Multivector, basis_blade, e1, e2, e3, e4, e5, einf, eo
from .points import Point, down, up
from .versors import (
    Motor,
    as_motor,
    chain,
    coordinates,
    from_coordinates,
    from_matrix,
    motor,
    motor_exp,
    motor_log,
    normalize_motor,
    reflect,
    rotation_matrix,
    rotor,
    sandwich,
    twist_motor,
    to_matrix,
    transform_points,
    translator,
)

__all__ = [
    "Multivector", "basis_blade", "e1", "e2", "e3", "e4", "e5", "einf", "eo", "E", "I_e",
    "I_c", "Point", "up", "down", "Sphere", "Plane", "Circle", "Line", "PointPair",
    "sphere", "sphere_through", "plane", "plane_through", "circle_through", "line",
    "line_through", "point_pair", "intersect_line_plane", "intersect_line_sphere",
    "intersect_planes", "Motor", "as_motor", "coordinates", "from_coordinates", "translator",
    "rotor", "rotation_matrix", "motor", "sandwich", "twist_motor", "reflect", "chain",
    "motor_exp", "motor_log", "normalize_motor", "to_matrix", "from_matrix", "transform_points",
]
