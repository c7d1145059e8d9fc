"""SDF models of objects for Drake, written as text (this module never imports pydrake).

``object_sdf(obj)`` writes, into a cache directory keyed by everything that shapes the
file, an SDF with: a visual mesh (OBJ) in a distinctive colour, collision geometry (the
exact primitive its constructor gave, ``obj.primitive``, as the library's cylinders,
disks, boxes and spheres do; the convex pieces of a solid of revolution or of an
extrusion that is not convex; otherwise the convex hull of the mesh, declared convex),
compliant hydroelastic contact with a resolution hint, friction, mass properties from the
closed mesh, and a frame ``object_surface`` at the origin of H (the object's frame O,
which is also the body frame).
"""

import hashlib
import os
import pickle
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .mesh import hull_mesh, is_closed, mass_properties, revolution_mesh, write_obj
from .surface import ParametricSurface

#: Default contact and look of objects (docs/conventions.md).
DEFAULT_DENSITY = 500.0          # kg/m³: a light plastic object
DEFAULT_FRICTION = 0.8
DEFAULT_MODULUS = 1.0e6          # Pa: a firm rubbery/plastic surface
DEFAULT_COLOR = (0.95, 0.45, 0.05, 1.0)   # a saturated orange, easy to segment
RELAXATION_TIME = 0.1
#: Bump when the generated files change, so old cache entries are not reused.
FORMAT_VERSION = 5


def cache_directory() -> Path:
    """Where generated object models go: $DRAKE_GRASP_CACHE, else ~/.cache/drake_grasp."""
    root = os.environ.get("DRAKE_GRASP_CACHE") or Path.home() / ".cache" / "drake_grasp"
    return Path(root) / "objects"


def read_cached(path: Path, kind: type) -> Any:
    """The ``kind`` pickled at ``path`` (a cache entry), or None when there is none; an
    entry that cannot be read, or holds something else, is removed (to be built again)."""
    if not path.is_file():
        return None
    try:
        with open(path, "rb") as f:
            value = pickle.load(f)
        if isinstance(value, kind):
            return value
    except Exception:                   # any damage to an entry: it is built again
        pass
    path.unlink(missing_ok=True)
    return None


def write_cached(path: Path, value: Any) -> None:
    """Pickle ``value`` to ``path`` (a cache entry) through a temporary file of its own,
    so that a reader in another process or thread never sees half of it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.",
                                     delete=False) as out:
        temporary = Path(out.name)
        try:
            pickle.dump(value, out, protocol=pickle.HIGHEST_PROTOCOL)
        except BaseException:
            out.close()
            temporary.unlink(missing_ok=True)
            raise
    temporary.replace(path)


def _n(value: float) -> str:
    """Shortest text that reads back as the same float."""
    return repr(float(value))


def _primitive(obj: ParametricSurface) -> tuple[str, str] | None:
    """(SDF geometry text, pose text) of the surface's exact primitive, or None."""
    primitive = obj.primitive
    if primitive is None:
        return None
    pose = " ".join(map(_n, primitive.center)) + " 0 0 0"
    if primitive.shape == "cylinder":
        radius, length = primitive.size
        return (f"<cylinder><radius>{_n(radius)}</radius><length>{_n(length)}</length>"
                "</cylinder>", pose)
    if primitive.shape == "box":
        return f"<box><size>{' '.join(map(_n, primitive.size))}</size></box>", pose
    return f"<sphere><radius>{_n(primitive.size[0])}</radius></sphere>", pose


def convex_pieces(profile: np.ndarray, tolerance: float = 1e-9) -> list[np.ndarray]:
    """A solid of revolution's closed profile (from the axis to the axis) cut into the
    profiles of convex solids: a solid of revolution is convex where its radius r(z) is
    concave, so each piece is a longest run of the side whose slopes dr/dz do not rise,
    closed by the axis. The side is the profile but for flat caps (a first or last
    segment at one height); it may run up or down in z. One piece if the solid is convex;
    none (then its hull is used) if the side does not run monotonically in z."""
    side = np.asarray(profile, dtype=float)
    if side[0, 1] == side[1, 1]:                  # a flat bottom cap: not part of the side
        side = side[1:]
    if side[-1, 1] == side[-2, 1]:                # a flat top cap
        side = side[:-1]
    if len(side) >= 2 and np.all(np.diff(side[:, 1]) < 0):
        side = side[::-1]                         # listed from the top down
    if len(side) < 2 or not np.all(np.diff(side[:, 1]) > 0):
        return []
    slopes = np.diff(side[:, 0]) / np.diff(side[:, 1])
    cuts = [0] + [k for k in range(1, len(slopes)) if slopes[k] > slopes[k - 1] + tolerance]
    cuts.append(len(side) - 1)
    pieces = []
    for start, end in zip(cuts[:-1], cuts[1:]):
        run = side[start:end + 1]
        ends = [[[0.0, run[0, 1]]]] if run[0, 0] > 0 else [np.empty((0, 2))]
        tops = [[[0.0, run[-1, 1]]]] if run[-1, 0] > 0 else [np.empty((0, 2))]
        pieces.append(np.concatenate(ends + [run] + tops))
    return pieces


def section_pieces(polygon: np.ndarray, tolerance: float = 1e-12) -> list[np.ndarray]:
    """A cross-section (n, 2), counter-clockwise and star-shaped about the origin, cut into
    convex polygons that meet along rays from the origin and together are the section:
    each is the origin and a longest run of corners that turns left all along, spanning
    less than 180° about the origin. One piece if the section is convex."""
    polygon = np.asarray(polygon, dtype=float)
    n = len(polygon)

    def cross(u: np.ndarray, v: np.ndarray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    def turn(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
        return cross(b - a, c - b)

    reflex = [i for i in range(n)
              if turn(polygon[i - 1], polygon[i], polygon[(i + 1) % n]) < -tolerance]
    if not reflex:
        return [polygon]
    ring = np.roll(polygon, -reflex[0], axis=0)          # start at a reflex corner
    ring = np.vstack([ring, ring[:1]])
    pieces, start = [], 0
    while start < n:
        end = start + 1
        while (end < n and turn(ring[end - 1], ring[end], ring[end + 1]) >= -tolerance
               and cross(ring[start], ring[end + 1]) > tolerance):
            end += 1
        pieces.append(np.vstack([[0.0, 0.0], ring[start:end + 1]]))
        start = end
    return pieces


def _collision(obj: ParametricSurface, vertices: np.ndarray,
               folder: Path) -> list[tuple[str, str]]:
    """The collision geometries ((SDF geometry text, pose text), ...) of ``obj``: its
    primitive; or the convex pieces of an extrusion or of a solid of revolution that is
    not convex (its hull would fill its valleys, necks and waists, so the hand could not
    reach them); or the convex hull of its mesh. The meshes are written into ``folder``."""
    primitive = _primitive(obj)
    if primitive is not None:
        return [primitive]
    sections = [] if obj.section is None else section_pieces(obj.section[0])
    if obj.section is not None and len(sections) > 1:
        _, z0, z1 = obj.section
        geometries = []
        for k, piece in enumerate(sections):
            prism = np.vstack([np.column_stack([piece, np.full(len(piece), z)])
                               for z in (z0, z1)])
            write_obj(folder / f"collision_{k}.obj", *hull_mesh(prism))
            geometries.append((f"<mesh><uri>collision_{k}.obj</uri><drake:declare_convex/>"
                               "</mesh>", "0 0 0 0 0 0"))
        return geometries
    pieces = convex_pieces(obj.profile) if obj.profile is not None else []
    if len(pieces) < 2:
        hull_vertices, hull_triangles = hull_mesh(vertices)
        write_obj(folder / "collision.obj", hull_vertices, hull_triangles)
        return [("<mesh><uri>collision.obj</uri><drake:declare_convex/></mesh>",
                 "0 0 0 0 0 0")]
    geometries = []
    for k, piece in enumerate(pieces):
        write_obj(folder / f"collision_{k}.obj", *revolution_mesh(piece, 128))
        geometries.append((f"<mesh><uri>collision_{k}.obj</uri><drake:declare_convex/></mesh>",
                           "0 0 0 0 0 0"))
    return geometries


def object_sdf(obj: ParametricSurface, mass: float | None = None,
               density: float | None = None, friction: float = DEFAULT_FRICTION,
               hydroelastic_modulus: float = DEFAULT_MODULUS,
               color: Sequence[float] | np.ndarray = DEFAULT_COLOR, resolution: int = 48,
               cache_dir: str | os.PathLike[str] | None = None,
               com_offset: Sequence[float] = (0.0, 0.0, 0.0)) -> Path:
    """Write the SDF model of ``obj`` and return its path.

    Parameters
    ----------
    obj : ParametricSurface
    mass, density : float, optional
        Give at most one (kg, kg/m³); the default is density 500 kg/m³.
    friction : float
        Coulomb friction coefficient (``drake:mu_dynamic``).
    hydroelastic_modulus : float
        Pa, for the compliant hydroelastic collision geometry.
    color : (4,) RGBA in [0, 1]
    resolution : int
        Mesh resolution (see ``ParametricSurface.mesh``).
    cache_dir : path, optional
        Defaults to :func:`cache_directory`.
    com_offset : (3,) floats
        Where the centre of mass stands from the solid's centroid (m, object frame):
        an object of uneven density. The rotational inertia about the moved centre of
        mass is the solid's about its centroid.

    Returns
    -------
    Path
        The ``.sdf`` file; its model is named ``obj.name`` and its body ``obj.name``.

    Raises
    ------
    ValueError
        For both mass and density, non-positive values, or a surface without volume.
    """
    if mass is not None and density is not None:
        raise ValueError("give mass or density, not both")
    for name, value in (("mass", mass), ("density", density), ("friction", friction),
                        ("hydroelastic_modulus", hydroelastic_modulus)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0; got {value!r}")
    com_offset = tuple(float(c) for c in com_offset)
    if len(com_offset) != 3 or not all(np.isfinite(com_offset)):
        raise ValueError(f"com_offset must be 3 finite numbers (m); got {com_offset}")
    color = tuple(float(c) for c in color)
    if len(color) != 4 or not all(0 <= c <= 1 for c in color):
        raise ValueError(f"color must be RGBA in [0, 1]; got {color}")

    vertices, triangles = obj.mesh(resolution)
    spread = np.linalg.svd(vertices - vertices.mean(axis=0), compute_uv=False)
    if not spread[-1] > 1e-9 * max(spread[0], 1e-12):
        raise ValueError(f"object {obj.name!r} is flat or a point: it has no volume to give "
                         "a body")
    solid = (vertices, triangles) if is_closed(triangles) else hull_mesh(vertices)
    properties = mass_properties(*solid)
    if mass is None:
        mass = (DEFAULT_DENSITY if density is None else density) * properties.volume
    inertia = properties.scaled(mass)

    # The shape enters through its mesh: two user surfaces may share a name.
    shape = hashlib.sha1(np.round(vertices, 9).tobytes() + triangles.tobytes()).hexdigest()
    section = None if obj.section is None else (np.round(obj.section[0], 9).tolist(),
                                                 *obj.section[1:])
    key = repr((FORMAT_VERSION, obj.key, shape, obj.primitive, section, float(mass),
                float(friction), float(hydroelastic_modulus), color, int(resolution),
                RELAXATION_TIME) + ((com_offset,) if any(com_offset) else ()))
    folder = Path(cache_dir or cache_directory()) / (
        f"{obj.name}_{hashlib.sha1(key.encode()).hexdigest()[:16]}")
    sdf_path = folder / f"{obj.name}.sdf"
    if sdf_path.is_file():
        return sdf_path
    folder.mkdir(parents=True, exist_ok=True)
    write_obj(folder / "visual.obj", vertices, triangles)
    hint = max(obj.size / 10.0, 1e-3)
    collisions = "".join(f"""
    <collision name="collision{'' if k == 0 else f'_{k}'}">
      <pose>{pose}</pose>
      <geometry>{geometry}</geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus>{_n(hydroelastic_modulus)}</drake:hydroelastic_modulus>
        <drake:mesh_resolution_hint>{_n(hint)}</drake:mesh_resolution_hint>
        <drake:mu_dynamic>{_n(friction)}</drake:mu_dynamic>
        <drake:relaxation_time>{RELAXATION_TIME}</drake:relaxation_time>
      </drake:proximity_properties>
    </collision>""" for k, (geometry, pose) in enumerate(_collision(obj, vertices, folder)))
    ixx, iyy, izz = np.diag(inertia)
    ixy, ixz, iyz = inertia[0, 1], inertia[0, 2], inertia[1, 2]
    c = properties.centroid + np.asarray(com_offset)
    text = f"""<?xml version="1.0"?>
<!-- drake_grasp object model: {obj!r}; generated by drake_grasp.objects.object_sdf -->
<sdf version="1.9" xmlns:drake="http://drake.mit.edu">
<model name="{obj.name}">
  <link name="{obj.name}">
    <inertial>
      <pose>{_n(c[0])} {_n(c[1])} {_n(c[2])} 0 0 0</pose>
      <mass>{_n(mass)}</mass>
      <inertia><ixx>{_n(ixx)}</ixx><iyy>{_n(iyy)}</iyy><izz>{_n(izz)}</izz>
        <ixy>{_n(ixy)}</ixy><ixz>{_n(ixz)}</ixz><iyz>{_n(iyz)}</iyz></inertia>
    </inertial>
    <visual name="visual">
      <geometry><mesh><uri>visual.obj</uri></mesh></geometry>
      <material><diffuse>{" ".join(map(_n, color))}</diffuse></material>
    </visual>{collisions}
  </link>
  <frame name="object_surface" attached_to="{obj.name}">
    <pose>0 0 0 0 0 0</pose>
  </frame>
</model>
</sdf>
"""
    temporary = folder / f".{obj.name}.sdf.{os.getpid()}"
    temporary.write_text(text)
    temporary.replace(sdf_path)   # atomic: a reader never sees a half-written file
    return sdf_path
