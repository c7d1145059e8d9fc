"""The offline catalogue of grasp targets of an object (sec. 8: "computed off line for
each style of grasping of each object"), cached on disk."""

import hashlib
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from collections.abc import Iterable


from ..hand import BarrettKinematics, BarrettParams
from ..objects import (ParametricSurface, Symmetry, cache_directory, read_cached,
                       write_cached)
from ..objects.distance import SurfaceDistance
from .candidates import GraspCandidate
from .closing import SPREADS, closing_targets
from .planner import object_model, plan_grasps, support_plane
from .target import GraspTarget, solve_target

#: Bump when targets are computed differently, so old cache entries are not reused.
CATALOG_VERSION = 15


@dataclass(frozen=True)
class TargetCatalog:
    """Feasible grasp targets of one object, best first within each style.

    Attributes
    ----------
    object_name : str
    targets : list of GraspTarget
        At most ``keep`` feasible targets per style, in the planner's order.
    reasons : dict
        For each requested style without a feasible target, why.
    seconds : float
        How long building the catalogue took (when it was built, also if it is read back
        from the cache).
    symmetry : Symmetry
        The object's symmetry, up to which the targets were planned: each also stands for
        its copies under it (:meth:`~drake_grasp.objects.Symmetry.copies`).
    cached : bool
        Whether this copy was read from the cache.
    """

    object_name: str
    targets: list[GraspTarget]
    reasons: dict[int, str]
    seconds: float
    symmetry: Symmetry = field(default_factory=Symmetry)
    cached: bool = False

    def for_style(self, style: int) -> list[GraspTarget]:
        """The targets of this style as their contacts show it (``GraspTarget.style``)."""
        return [t for t in self.targets if t.style == style]


def _source_digest() -> str:
    """A digest of the code that computes targets, so a cached catalogue from other code is
    never read back."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha1()
    for folder in ("cga", "hand", "objects", "grasping"):
        for path in sorted((package / folder).glob("*.py")):
            digest.update(path.read_bytes())
    return digest.hexdigest()


def _key(obj: ParametricSurface, styles: Iterable[int], hand: BarrettParams, friction: float,
         keep: int, pregrasp_distance: float, attempts: int) -> str:
    vertices, _ = obj.mesh(24)
    shape = hashlib.sha1(vertices.round(9).tobytes()).hexdigest()
    symmetry = obj.symmetry               # the targets are planned up to it
    group = (symmetry.kind, None if symmetry.axis is None else symmetry.axis.tolist(),
             symmetry.rotations.round(12).tolist(), symmetry.center.tolist())
    text = repr((CATALOG_VERSION, _source_digest(), obj.key, shape, group, tuple(styles), hand,
                 float(friction), int(keep), float(pregrasp_distance), int(attempts)))
    return hashlib.sha1(text.encode()).hexdigest()[:20]


def build_target_catalog(obj: ParametricSurface, styles: Iterable[int] = (1, 2, 3),
                         hand: BarrettParams = BarrettParams(), friction: float = 0.5,
                         keep: int = 2, pregrasp_distance: float = 0.08,
                         cache_dir: str | os.PathLike[str] | None = None,
                         use_cache: bool = True, attempts: int = 2) -> TargetCatalog:
    """Plan grasps, solve their targets, keep the feasible ones (``keep`` per style, from
    at most ``attempts`` candidates per style, best first; a style with none among those
    tries as many more). When no style has one then, each style's other candidates are
    solved, best first, until one is feasible. When no
    style has one, the hand is closed on the object
    (:func:`~drake_grasp.grasping.closing.closing_targets`: the hand shapes of styles 1
    and 3, in the order of ``styles``).

    The catalogue is cached under ``cache_dir`` (default: the objects' cache directory's
    sibling ``targets``), keyed by the object's shape and parameters, the hand's
    parameters, every argument and a digest of the code; a second call returns it at once.
    """
    if not (isinstance(keep, int) and keep >= 1):
        raise ValueError(f"keep must be a positive integer; got {keep!r}")
    if not (isinstance(attempts, int) and attempts >= 1):
        raise ValueError(f"attempts must be a positive integer; got {attempts!r}")
    styles = tuple(styles)                      # read more than once
    if not styles or len(set(styles)) != len(styles) or not set(styles) <= {1, 2, 3}:
        raise ValueError(f"styles must be distinct styles from 1, 2, 3; got {styles!r}")
    folder = Path(cache_dir or cache_directory().parent / "targets")
    key = _key(obj, styles, hand, friction, keep, pregrasp_distance, attempts)
    path = folder / f"{obj.name}_{key}.pkl"
    cached = read_cached(path, TargetCatalog) if use_cache else None
    if cached is not None:
        return replace(cached, cached=True)
    start = time.perf_counter()
    support = support_plane(obj)
    up = support[0]
    model = object_model(obj)
    plan = plan_grasps(obj, styles=styles, hand=hand, friction=friction, support=support,
                       model=model)
    kinematics = BarrettKinematics(hand)
    distance = SurfaceDistance(obj) if obj.closed else None
    targets, reasons = [], dict(plan.reasons)

    def solved(candidates: list[GraspCandidate], wanted: int) -> tuple[list[GraspTarget],
                                                                       str | None]:
        """The first ``wanted`` feasible targets of ``candidates`` (solved in turn), and
        the first infeasible one's reason."""
        found, first_reason = [], None
        for grasp in candidates:
            target = solve_target(obj, grasp, kinematics, pregrasp_distance, distance=distance,
                                  friction=friction, model=model)
            if target.feasible:
                found.append(target)
                if len(found) == wanted:
                    break
            elif first_reason is None:
                first_reason = target.reason
        return found, first_reason

    ranked = {style: [g for g in plan if g.style == style] for style in styles}
    for style in styles:
        found, first_reason = solved(ranked[style][:attempts], keep)
        targets.extend(found)
        if not found and style not in reasons:
            reasons[style] = f"no feasible target: {first_reason}"     # the best-ranked's
    # A style whose best-ranked candidates gave none: as many more, so that every style
    # the object has is in its table (style 2's palm sites are ranked by a guess of where
    # the fingers land; a box's first two sites put the palm on its edge).
    for style in styles:
        if not any(t.style == style for t in targets):
            found, _ = solved(ranked[style][attempts:2 * attempts], keep)
            targets.extend(found)
            if found:
                reasons.pop(style, None)
    # None of the best-ranked candidates gave a target: the others, until one does.
    for style in styles:
        if targets:
            break
        found, _ = solved(ranked[style][2 * attempts:], 1)
        targets.extend(found)
        if found:
            del reasons[style]
    # No style found a target from the planner's contacts: close the hand on the object.
    for style in [s for s in styles if s in SPREADS]:
        if targets or distance is None:
            break
        found, closing_reason = closing_targets(obj, style, kinematics, model, distance,
                                                support, friction, pregrasp_distance, up, keep)
        targets.extend(found)
        if found:
            del reasons[style]
        elif closing_reason:
            reasons[style] += (f"; closing the hand on it from above and the sides, most "
                               f"often {closing_reason}")
    for style in styles:
        shown = sorted({t.style for t in targets if t.grasp.style == style} - {style})
        if shown and style not in reasons and not any(t.style == style for t in targets):
            reasons[style] = (f"the search for style {style} found only grasps of style "
                              f"{' and '.join(map(str, shown))} by their contacts (a parallel "
                              f"pinch is style 3)")
    catalog = TargetCatalog(obj.name, targets, reasons, time.perf_counter() - start,
                            obj.symmetry)
    if use_cache:
        write_cached(path, catalog)
    return catalog
