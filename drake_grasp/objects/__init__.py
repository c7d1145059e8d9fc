"""Objects as parametric surfaces H(s, t) (section 7 of the paper, eqs. 41-46), their
meshes and mass properties, and SDF models for Drake (written as text: no pydrake)."""

from .library import (
    GRASPABLE,
    LIBRARY,
    bottle,
    box,
    cup,
    cylinder,
    disk,
    from_function,
    make_object,
    particle,
    plane_patch,
    sphere,
    surface_of_revolution,
    table1_cylinder,
)
from .distance import SurfaceDistance
from .families import FAMILIES, random_object
from .imported import import_surface
from .mesh import MassProperties, is_closed, mass_properties
from .sdf import cache_directory, object_sdf, read_cached, write_cached
from .surface import ParametricSurface, Primitive
from .symmetry import Symmetry
from .symmetry_search import check_symmetry, find_symmetry

__all__ = [
    "ParametricSurface", "Primitive", "Symmetry", "make_object", "LIBRARY", "GRASPABLE", "cylinder",
    "box", "sphere", "disk", "bottle", "cup", "surface_of_revolution", "from_function",
    "particle", "table1_cylinder", "plane_patch", "mass_properties", "MassProperties",
    "is_closed", "object_sdf", "cache_directory", "read_cached", "write_cached",
    "import_surface", "FAMILIES", "random_object", "find_symmetry", "check_symmetry", "SurfaceDistance",
]
