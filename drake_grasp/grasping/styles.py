"""The three grasp styles of section 7 (eqs. 43-51), as searches over H(s, t).

Each search samples the surface, picks initial contact sets exhaustively and
vectorised, and refines them with least squares on (s_i, t_i) until the style's
equations hold (to 1e-9 in units of the object's size). The centre of mass c is the
solid's (from its closed mesh; eq. 45's mean of H differs for non-uniform
parametrisations, see paper-notes.md); λ, the torque scale, is the largest distance from
c to the surface.
"""

from collections.abc import Callable
from itertools import combinations

import numpy as np
from numpy.typing import ArrayLike

from ..cga import plane_through, rotation_matrix
from .candidates import GraspCandidate, ObjectModel, PalmContact
from .quality import grasp_quality
from .reach import HandReach

#: Residual (relative to the object's size) below which a refined grasp is accepted.
TOLERANCE = 1e-9
#: Style 3's line-of-action spacing (sec. 7.3): F1 to F2, and each of them to F3 (m).
PAIR_SPACING, HALF_SPACING = 0.050, 0.025
#: Style 2's spacing of the three palm points (sec. 7.2) (m).
PALM_SPACING = 0.025
#: How many contact sets each search refines, and keeps at most.
REFINE, KEEP = 16, 6
#: Rings (beyond the paper, see ``rings``): the share of the friction cone the contacts
#: may use to carry the net force along the axis, the profile samples searched for steep
#: sides, and the levels scored on each side.
RING_FRICTION_SHARE = 0.5
RING_PROFILE_SAMPLES = 400
RING_LEVELS = 5

#: Two contact normals within this angle (rad) of each other, and the third within it of
#: opposing them, make a parallel pinch (:func:`style_of`).
PARALLEL_ANGLE = float(np.radians(10.0))

#: ``residual(points (R, k, 3), normals (R, k, 3), rows (R,)) -> (R, m)`` of :func:`_refine`
#: (any arguments: a lambda with a default argument must fit).
Residual = Callable[..., np.ndarray]
#: (up, height, tip radius): a support plane and the rounded fingertip's radius.
TipSupport = tuple[np.ndarray, float, float]


def style_of(grasp: GraspCandidate) -> int:
    """The grasp's style as its contacts show it, whichever search found it
    (``grasp.style``): 2 with a palm contact (sec. 7.2); 3 for a parallel pinch, two
    normals within PARALLEL_ANGLE of each other and the third within it of opposing them
    (sec. 7.3); else the search's style.

    Examples
    --------
    >>> import numpy as np
    >>> from dataclasses import replace
    >>> from drake_grasp.grasping import plan_grasps
    >>> from drake_grasp.objects import make_object
    >>> grasp = plan_grasps(make_object("box")).best(1)
    >>> pinch = replace(grasp, normals=np.array([[1.0, 0, 0], [1.0, 0, 0], [-1.0, 0, 0]]))
    >>> style_of(pinch)
    3
    """
    if grasp.palm is not None:
        return 2
    normals = grasp.normals / np.linalg.norm(grasp.normals, axis=1, keepdims=True)
    cosines = normals @ normals.T
    limit = np.cos(PARALLEL_ANGLE)
    for pair in combinations(range(3), 2):
        (lone,) = set(range(3)) - set(pair)
        if cosines[pair] > limit and (cosines[lone, list(pair)] < -limit).all():
            return 3
    return grasp.style


def _evaluate(model: ObjectModel, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points and normals (..., 3) at params (..., 2)."""
    s, t = params[..., 0], params[..., 1]
    return model.surface.points(s, t), model.surface.normals(s, t)


def _refine(model: ObjectModel, initial: np.ndarray, residual: Residual, iterations: int = 25,
            step: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """Batched Levenberg-Marquardt over the (s, t) of each contact, within [0, 1].

    Parameters
    ----------
    initial : (B, k, 2) array
        B independent problems of k contacts each.
    residual : callable
        ``residual(points (R, k, 3), normals (R, k, 3), rows (R,)) -> (R, m)``, where
        ``rows`` says which of the B problems each row belongs to.

    Returns
    -------
    params : (B, k, 2) array
    cost : (B,) array
        The residual's norm at the result.
    """
    x = np.array(initial, dtype=float).reshape(len(initial), -1)
    shape = np.shape(initial)
    n = x.shape[1]

    problems = np.arange(len(x))
    # t (the odd columns) wraps around where the surface closes on itself in t.
    wraps = np.zeros(n, dtype=bool)
    wraps[1::2] = model.surface.periodic_t

    def bounded(values):
        return np.where(wraps, values % 1.0, np.clip(values, 0.0, 1.0))

    def f(values):
        return residual(*_evaluate(model, values.reshape(shape)), problems)

    r = f(x)
    cost = np.linalg.norm(r, axis=-1)
    damping = np.full(len(x), 1e-3)
    stalled = 0
    for _ in range(iterations):
        active = cost > TOLERANCE
        if not active.any() or stalled >= 4:
            break
        # Forward differences, all n columns of all B problems in one evaluation.
        direction = np.where(wraps | (x + step <= 1.0), step, -step)           # (B, n)
        moved = np.repeat(x[None], n, axis=0)                                  # (n, B, n)
        moved[np.arange(n), :, np.arange(n)] += direction.T
        shifted = residual(*_evaluate(model, bounded(moved).reshape((n * len(x),) + shape[1:])),
                           np.tile(problems, n))
        J = np.moveaxis((shifted.reshape(n, len(x), -1) - r) / direction.T[..., None], 0, -1)
        normal = np.einsum("bmi,bmj->bij", J, J)
        gradient = np.einsum("bmi,bm->bi", J, r)
        diagonal = np.diagonal(normal, axis1=1, axis2=2)
        # Marquardt's scaling, plus a small absolute term: symmetric objects leave
        # directions along which the residual does not change (J^T J is singular).
        floor = 1e-10 * (diagonal.max(-1) + 1e-30)
        scaled = normal + np.eye(n) * (damping[:, None] * diagonal + floor[:, None])[:, None, :]
        delta = -np.linalg.solve(scaled, gradient[..., None])[..., 0]
        trial = bounded(x + delta)
        r_trial = f(trial)
        cost_trial = np.linalg.norm(r_trial, axis=-1)
        better = active & (cost_trial < cost)
        stalled = 0 if np.any(better) else stalled + 1
        x[better], r[better], cost[better] = trial[better], r_trial[better], cost_trial[better]
        damping = np.where(better, np.maximum(damping / 3.0, 1e-9), np.minimum(damping * 4.0, 1e8))
    return x.reshape(shape), cost


def _equilibrium(model: ObjectModel, contacts: np.ndarray, normals: np.ndarray,
                 forces: np.ndarray) -> tuple[float, float]:
    """(|Σ f N| / Σ f, |Σ f (p - c) × N| / (λ Σ f)) for pushing forces f (normal magnitudes)."""
    total = forces.sum()
    net_force = np.linalg.norm((forces[:, None] * normals).sum(0)) / total
    moments = np.cross(contacts - model.center, normals) * forces[:, None]
    return float(net_force), float(np.linalg.norm(moments.sum(0)) / (model.torque_scale * total))


def _candidate(model: ObjectModel, style: int, params: np.ndarray, forces: np.ndarray,
               friction: float, palm: PalmContact | None = None,
               palm_forces: np.ndarray | None = None) -> GraspCandidate:
    contacts, normals = _evaluate(model, params)
    all_points, all_normals, all_forces = contacts, normals, forces
    if palm is not None:
        all_points = np.vstack([contacts, palm.points])
        all_normals = np.vstack([normals, palm.normals])
        all_forces = np.concatenate([forces, palm_forces])
    net_force, net_moment = _equilibrium(model, all_points, all_normals, all_forces)
    quality = grasp_quality(all_points, all_normals, friction, model.center, model.torque_scale)
    return GraspCandidate(style, params, contacts, normals, forces, net_force, net_moment,
                          quality, palm)


def _equivalent(model: ObjectModel, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two contact sets (3, 3) are one grasp up to the object's symmetry, within
    2% of its size (:meth:`~drake_grasp.objects.Symmetry.same_contacts`)."""
    return model.surface.symmetry.same_contacts(a, b, 0.02 * model.surface.size)


def _spread_subset(indices: np.ndarray, points: np.ndarray, count: int) -> np.ndarray:
    """At most ``count`` of ``indices``, spread over the surface (farthest-point order)."""
    if len(indices) <= count:
        return indices
    chosen = [indices[0]]
    distance = np.linalg.norm(points[indices] - points[indices[0]], axis=-1)
    for _ in range(count - 1):
        chosen.append(indices[int(np.argmax(distance))])
        distance = np.minimum(distance, np.linalg.norm(points[indices] - points[chosen[-1]],
                                                       axis=-1))
    return np.array(chosen)


def _finger_rows(lone: int) -> list[int]:
    """Row order (F1, F2, F3): F3 takes contact ``lone`` (the lone, larger force); F1 and
    F2 the other two in the order found. Which of them is F1 is the target solver's
    choice (it tries both)."""
    return [i for i in range(3) if i != lone] + [lone]


# ---- style 1 ---------------------------------------------------------------------------

def _style1_residual(model: ObjectModel) -> Residual:
    """Eqs. (43-44) for equal forces: Σ N = 0 and Σ (p - c) × N = 0 (over the size)."""
    size = model.surface.size

    def residual(points: np.ndarray, normals: np.ndarray, rows: np.ndarray) -> np.ndarray:
        moment = np.cross(points - model.center, normals).sum(-2)
        return np.concatenate([normals.sum(-2), moment / size], axis=-1)
    return residual


def _accept(model: ObjectModel, style: int, params: np.ndarray, costs: np.ndarray,
            forces: np.ndarray, friction: float, reach: HandReach | None,
            lone: int = 2) -> list[GraspCandidate]:
    """Candidates of the refined params (B, 3, 2) that converged, that the hand reaches
    and that differ from each other up to the object's symmetry (their quality computed
    for those only)."""
    kept: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for candidate_params, cost, force in zip(params, costs, forces):
        if cost > TOLERANCE:
            continue
        contacts, _ = _evaluate(model, candidate_params)
        gaps = [np.linalg.norm(contacts[i] - contacts[j]) for i, j in combinations(range(3), 2)]
        if min(gaps) < 0.05 * model.surface.size:
            continue
        order = _finger_rows(lone)
        contacts = contacts[order]
        if reach is not None and reach.problems(contacts):
            continue
        if any(_equivalent(model, contacts, other) for other, *_ in kept):
            continue
        kept.append((contacts, candidate_params[order], force[order]))
    return [_candidate(model, style, p, f, friction) for _, p, f in kept[:KEEP]]


def refine_style1(model: ObjectModel, initial: ArrayLike, friction: float,
                  reach: HandReach | None = None) -> list[GraspCandidate]:
    """Refine contact sets (B, 3, 2) (or one, (3, 2)) to equal forces in equilibrium,
    eqs. (43-44). Returns the candidates that converge (and, with ``reach``, that the
    hand can take)."""
    initial = np.asarray(initial, dtype=float).reshape(-1, 3, 2)
    params, costs = _refine(model, initial, _style1_residual(model))
    forces = np.full((len(params), 3), 1.0 / 3)
    return _accept(model, 1, params, costs, forces, friction, reach)


def reflect_normal(n3: np.ndarray, n1: np.ndarray) -> np.ndarray:
    """N3 N1 N3⁻¹ of eq. (47) for unit vectors (..., 3): the reflection of N1 in the line
    of N3, expanded as 2 (N1·N3) N3 - N1 (tests check it against the geometric product)."""
    return 2.0 * np.sum(n1 * n3, axis=-1)[..., None] * n3 - n1


def style1(model: ObjectModel, friction: float, reach: HandReach | None,
           support: TipSupport | None = None) -> tuple[list[GraspCandidate], str]:
    """Style 1 (sec. 7.1): equal forces through the centre of mass, else eq. (47); on a
    solid of revolution also the frictional rings of :func:`rings` (beyond the paper).

    Returns (candidates, reason): the reason says why there are none.
    """
    found, reason = _style1_frictionless(model, friction, reach, support)
    if support is not None:
        found = [c for c in found if tip_above_support(c.contacts, c.normals, support).all()]
        if not found and not reason:
            reason = ("every frictionless grasp has a contact that a fingertip could only "
                      "touch from below the support")
    ring_grasps, ring_reason = rings(model, friction, reach, support)
    found += [ring for ring in ring_grasps
              if not any(_equivalent(model, ring.contacts, other.contacts) for other in found)]
    if found:
        return found, ""
    if model.surface.symmetry.of_revolution:
        reason += f"; rings: {ring_reason}"
    return [], reason


def _style1_frictionless(model: ObjectModel, friction: float, reach: HandReach | None,
                         support: TipSupport | None = None) -> tuple[list[GraspCandidate], str]:
    """The paper's style 1: equal forces through the centre of mass, else eq. (47); the
    searches start from samples a fingertip touches above ``support``."""
    size = model.surface.size
    arm = model.surface.moment_arm(model.params[:, 0], model.params[:, 1], model.center)
    touchable = _touchable(model, support)
    critical = np.flatnonzero((arm < 0.05 * model.torque_scale) & touchable)   # near eq. (46)
    if len(critical) >= 3:
        pool = _spread_subset(critical, model.points, 40)
        triples = np.array(list(combinations(range(len(pool)), 3)))
        sums = np.linalg.norm(model.normals[pool][triples].sum(axis=1), axis=-1)   # eq. (43)
        order = np.argsort(sums)[:REFINE]
        order = order[sums[order] < 0.3]
        if len(order):
            found = refine_style1(model, model.params[pool[triples[order]]], friction, reach)
            if found:
                return found, ""
    # Relaxed (eq. 47): N2 = N3 N1 N3⁻¹, forces (f, f, -2 f N1·N3).
    pool = _spread_subset(np.flatnonzero(touchable), model.points, 48)
    if len(pool) < 3:
        return [], "fewer than three surface points can be touched above the support"
    triples = np.array(list(combinations(range(len(pool)), 3)))
    triples = np.concatenate([triples, triples[:, [1, 2, 0]], triples[:, [2, 0, 1]]])
    n1, n2, n3 = (model.normals[pool][triples[:, i]] for i in range(3))
    mismatch = np.linalg.norm(reflect_normal(n3, n1) - n2, axis=-1)
    opposing = np.sum(n1 * n3, axis=-1) < -0.2
    order = np.argsort(np.where(opposing, mismatch, np.inf))[:REFINE]
    order = order[opposing[order]]
    if len(order) == 0:
        return [], "no surface normals oppose each other: no grasp balances (eqs. 43-47)"

    def residual(points, normals, rows):
        N1, N2, N3 = normals[:, 0], normals[:, 1], normals[:, 2]
        weights = np.stack([np.ones(len(N1)), np.ones(len(N1)),
                            -2.0 * np.sum(N1 * N3, -1)], axis=-1)
        moment = (weights[..., None] * np.cross(points - model.center, normals)).sum(-2)
        return np.concatenate([reflect_normal(N3, N1) - N2, moment / size], axis=-1)

    params, costs = _refine(model, model.params[pool[triples[order]]], residual)
    _, normals = _evaluate(model, params)
    weight = -2.0 * np.sum(normals[:, 0] * normals[:, 2], axis=-1)
    forces = np.stack([np.ones_like(weight), np.ones_like(weight), weight], -1)
    forces /= forces.sum(-1, keepdims=True)
    costs = np.where(weight > 0.2, costs, np.inf)
    found = _accept(model, 1, params, costs, forces, friction, reach)
    if found:
        return found, ""
    return [], ("no three contacts balance with equal forces (eqs. 43-44) or with two equal "
                "forces symmetric about the third (eq. 47) within the hand's reach")


def rings(model: ObjectModel, friction: float, reach: HandReach | None,
          support: TipSupport | None = None) -> tuple[list[GraspCandidate], str]:
    """Frictional rings (an extension of style 1 beyond the paper): three equal forces
    120° apart about the axis a of a solid of revolution, in one cross-section.

    Across the axis their normal forces and moments cancel; along it they sum to
    3 f (N·a), which friction carries where the side is steep enough:
    |N·a| / sqrt(1 - (N·a)²) ≤ RING_FRICTION_SHARE μ. A taper (the cup) has no
    frictionless style-1 grasp on its side (every side normal points down), and a thin
    disk's frictionless rings sit too low for a fingertip above the table: a ring is
    their grasp.

    The profile is the meridian t = 0 of the surface (s along it, as
    ``surface_of_revolution`` builds it); each steep run of it is a side. With
    ``support`` = (up, height, tip radius) and the axis along ``up``, only the part of a
    side where a rounded tip of that radius touching it stays above the support plane
    counts; every ring kept has all three contacts so. RING_LEVELS distinct levels spread
    over each side are scored by their epsilon quality; of those within 1% of the best,
    the one nearest the side's middle is kept (it leaves the tips room from the side's
    ends). The other two contacts' (s, t) are found by projection.

    Returns (rings, reason): the reason says why there are none.
    """
    symmetry = model.surface.symmetry
    if not symmetry.of_revolution:
        return [], "the object is not a solid of revolution"
    if friction <= 0:
        return [], "without friction no ring holds"
    axis, origin = symmetry.axis, symmetry.center
    assert axis is not None                  # a solid of revolution has its axis
    s = np.linspace(0.0, 1.0, RING_PROFILE_SAMPLES)
    t0 = np.zeros_like(s)
    points, normals = model.surface.points(s, t0), model.surface.normals(s, t0)
    steep = np.abs(normals @ axis) <= np.sin(np.arctan(RING_FRICTION_SHARE * friction))
    radius = np.linalg.norm(np.cross(points - origin, axis), axis=-1)
    steep &= radius > 0.05 * model.surface.size
    if not steep.any():
        return [], "no side of the solid is steep enough for friction to hold a ring"
    if support is not None and abs(abs(axis @ support[0]) - 1.0) < 1e-9:
        steep &= tip_above_support(points, normals, support)
    # Contiguous runs of steep samples: the sides.
    edges = np.flatnonzero(np.diff(np.concatenate([[0], steep.astype(int), [0]])))
    turns = rotation_matrix(np.broadcast_to(axis, (3, 3)), [0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    found = []
    for first, end in zip(edges[::2], edges[1::2]):
        levels = np.unique(np.round(
            first + (np.arange(RING_LEVELS) + 0.5) / RING_LEVELS * (end - 1 - first)).astype(int))
        scored = []                                   # (level, candidate)
        for level in levels:
            targets = (points[level] - origin) @ np.swapaxes(turns, 1, 2) + origin
            target_normals = normals[level] @ np.swapaxes(turns, 1, 2)
            start = _nearest_sample(model, targets, target_normals)[None]
            start[0, 0] = (s[level], 0.0)
            params, cost = _refine(model, start, lambda p, n, rows, goal=targets:
                                   ((p - goal) / model.surface.size).reshape(len(p), -1))
            if cost[0] > TOLERANCE:
                continue
            contacts, contact_normals = _evaluate(model, params[0])
            if reach is not None and reach.problems(contacts):
                continue
            if support is not None and not tip_above_support(contacts, contact_normals,
                                                             support).all():
                continue
            scored.append((level, _candidate(model, 1, params[0], np.full(3, 1.0 / 3),
                                             friction)))
        if not scored:
            continue
        best = max(candidate.quality.epsilon for _, candidate in scored)
        middle = 0.5 * (first + end - 1)
        near_best = [(abs(level - middle), k) for k, (level, candidate) in enumerate(scored)
                     if candidate.quality.epsilon >= 0.99 * best]
        found.append(scored[min(near_best)[1]][1])
    found = [ring for i, ring in enumerate(found)
             if not any(_equivalent(model, ring.contacts, other.contacts) for other in found[:i])]
    if found:
        return found, ""
    return [], ("no ring on a steep side is within the hand's reach"
                + (" and above the support" if support is not None else ""))


def _touchable(model: ObjectModel, support: TipSupport | None) -> np.ndarray:
    """Which surface samples (M,) a rounded fingertip touches above ``support`` (all of
    them without one)."""
    if support is None:
        return np.ones(len(model.points), dtype=bool)
    return tip_above_support(model.points, model.normals, support)


def tip_above_support(points: np.ndarray, normals: np.ndarray,
                      support: TipSupport) -> np.ndarray:
    """Whether a rounded fingertip of radius r touching points (..., 3) of outward normals
    (..., 3) stays above the support plane, support = (up, height, r): its centre P + r N
    at least r above the plane (the tip's rounded end can face any way down)."""
    up, height, r = support
    return (points + r * normals) @ up - r >= height


# ---- style 3 ---------------------------------------------------------------------------

def style3(model: ObjectModel, friction: float, reach: HandReach | None,
           support: TipSupport | None = None) -> tuple[list[GraspCandidate], str]:
    """Style 3 (sec. 7.3): parallel forces F3 = 2 F1 = 2 F2, N1 = N2 = -N3 (eqs. 49-51),
    in the plane π_b = L_p · N through the principal axis, orthogonal to L_p, with the
    F1 and F2 lines of action 50 mm apart and F3's midway (25 mm from each); the search
    starts from samples a fingertip touches above ``support``.

    A strictly convex surface has no two points of one normal, so where no grasp meets
    N1 = N2 = -N3 the lines of action alone are solved for (F1 and F2 where the lines
    parallel to N3, 25 mm either side of F3's, leave the surface), and a grasp is kept
    if friction closes it (its quality's force closure): a pinch across an ellipsoid."""
    u = model.principal_axis
    size = model.surface.size
    side = np.flatnonzero((np.abs(model.normals @ u) < 0.1) & _touchable(model, support))
    if len(side) == 0:
        return [], "no surface normal is orthogonal to the principal axis L_p"
    third = _spread_subset(side, model.points, 48)
    p3, n3 = model.points[third], model.normals[third]                       # (T, 3)
    along = u - (n3 @ u)[:, None] * n3
    along /= np.linalg.norm(along, axis=-1, keepdims=True)
    pairs = []
    for sign in (1.0, -1.0):
        target = p3 + sign * HALF_SPACING * along                             # (T, 3)
        offset = model.points[None] - target[:, None]                         # (T, M, 3)
        off_line = np.linalg.norm(offset - np.sum(offset * n3[:, None], -1)[..., None]
                                  * n3[:, None], axis=-1)
        score = off_line / size + np.linalg.norm(model.normals[None] + n3[:, None], axis=-1)
        far = np.sum((model.points[None] - p3[:, None]) * n3[:, None], -1) < -1e-3
        pairs.append(np.argmin(np.where(far, score, np.inf), axis=1))
    scores = (np.linalg.norm(model.normals[pairs[0]] + n3, axis=-1)
              + np.linalg.norm(model.normals[pairs[1]] + n3, axis=-1))
    order = np.argsort(scores)[:REFINE]
    order = order[scores[order] < 0.5]
    if len(order) == 0:
        return [], "no two surface points face a third one's opposite normal (N1 = N2 = -N3)"
    initial = np.stack([model.params[pairs[0][order]], model.params[pairs[1][order]],
                        model.params[third[order]]], axis=1)

    def residual(points, normals, rows):
        N1, N2, N3 = normals[:, 0], normals[:, 1], normals[:, 2]
        direction = u - (N3 @ u)[:, None] * N3
        direction /= np.maximum(np.linalg.norm(direction, axis=-1, keepdims=True), 1e-12)
        lines = []
        for p, sign in ((points[:, 0], 1.0), (points[:, 1], -1.0)):
            offset = p - points[:, 2]
            lines.append((offset - np.sum(offset * N3, -1)[:, None] * N3
                          - sign * HALF_SPACING * direction) / size)
        # The forces lie in π_b = L_p · N3, the plane through L_p containing N3.
        in_plane = np.sum((points[:, 2] - model.center) * np.cross(u, N3), -1)[:, None] / size
        return np.concatenate([N1 - N2, N1 + N3, (N3 @ u)[:, None], in_plane, *lines],
                              axis=-1)

    def lines_only(points, normals, rows):
        return residual(points, normals, rows)[:, 6:]

    forces = np.tile([0.25, 0.25, 0.5], (len(initial), 1))                 # eq. (50)
    params, costs = _refine(model, initial, residual)
    found = _accept(model, 3, params, costs, forces, friction, reach)
    if found:
        return found, ""
    params, costs = _refine(model, initial, lines_only)
    found = [c for c in _accept(model, 3, params, costs, forces, friction, reach)
             if c.quality.force_closure]
    if found:
        return found, ""
    return [], ("no parallel grasp N1 = N2 = -N3 with lines of action 50 mm / 25 mm apart "
                "orthogonal to the principal axis within the hand's reach")


# ---- style 2 ---------------------------------------------------------------------------

def _nearest_sample(model: ObjectModel, targets: np.ndarray,
                    normals: np.ndarray) -> np.ndarray:
    """Params (..., 2) of the samples nearest target points with similar normals."""
    score = (np.linalg.norm(model.points - targets[..., None, :], axis=-1)
             + model.surface.size * np.linalg.norm(model.normals - normals[..., None, :], axis=-1))
    return model.params[np.argmin(score, axis=-1)]


def _bulge(model: ObjectModel, params: np.ndarray, points: np.ndarray,
           normal: np.ndarray) -> tuple[float, np.ndarray]:
    """How far (m) the surface under the palm triangle stands out past the plane π1 of
    its three points, towards the palm (0 on a flat face, the sagitta on a curved one),
    and the surface point that stands out most (where a flat palm touches)."""
    params = params.copy()
    if model.surface.periodic_t and np.ptp(params[:, 1]) > 0.5:
        params[params[:, 1] < 0.5, 1] += 1.0            # the short way round the seam
    low, high = params.min(axis=0), params.max(axis=0)
    s, t = np.meshgrid(np.linspace(low[0], high[0], 25), np.linspace(low[1], high[1], 25),
                       indexing="ij")
    samples = model.surface.points(s, t % 1.0 if model.surface.periodic_t else t).reshape(-1, 3)
    a, b, c = points
    # Inside the triangle (barycentric coordinates of the projection all >= 0).
    e1, e2, d = b - a, c - a, samples - a
    m = np.array([[e1 @ e1, e1 @ e2], [e1 @ e2, e2 @ e2]])
    beta, gamma = np.linalg.solve(m, np.stack([d @ e1, d @ e2]))
    inside = (beta >= 0) & (gamma >= 0) & (beta + gamma <= 1)
    height = np.where(inside, (samples - a) @ normal, -np.inf)
    top = int(np.argmax(height))
    if not height[top] > 0:
        return 0.0, points.mean(axis=0)
    return float(height[top]), samples[top]


def _balance(model: ObjectModel, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Non-negative force magnitudes (k,), summing to 1, that best balance the contacts."""
    from scipy.optimize import nnls

    rows = np.vstack([normals.T, np.cross(points - model.center, normals).T
                      / model.torque_scale, 10.0 * np.ones((1, len(points)))])
    target = np.zeros(len(rows))
    target[-1] = 10.0
    forces, _ = nnls(rows, target)
    return forces / forces.sum()


def style2(model: ObjectModel, friction: float, reach: HandReach,
           hand_width: float) -> tuple[list[GraspCandidate], str]:
    """Style 2 (sec. 7.2): the palm on the object, aligned with three points 25 mm apart
    whose normals are parallel to π_b (eq. 48), π_b the plane through the centre of mass
    orthogonal to the principal axis L_p. The palm pushes along -n(π1). The fingers'
    contacts rank the candidates only (the target's fingers land where they close,
    :mod:`drake_grasp.grasping.wrap`): F3 and F1/F2 at the points of the palm's
    cross-section whose normals are the palm's turned by ±120° about L_p (F1 and F2
    ± hand_width/2 along L_p), or the nearest samples where the surface has no such
    normals; the forces that balance all six contacts best (non-negative least squares)
    are the candidate's."""
    u = model.principal_axis
    size = model.surface.size
    height = (model.points - model.center) @ u
    parallel = np.flatnonzero((np.abs(model.normals @ u) < 0.05) & (np.abs(height) < 0.1 * size))
    if len(parallel) == 0:
        return [], "no surface point near π_b has its normal parallel to π_b (eq. 48)"
    sites = _spread_subset(parallel, model.points, 6)
    p0, n0 = model.points[sites], model.normals[sites]                    # (S, 3)
    tangent = np.cross(u, n0)
    # An equilateral triangle with its first edge along L_p, so that π1 stays parallel
    # to L_p (a palm resting on a body of revolution touches it along a line).
    along = np.array([0.5, -0.5, 0.0]) * PALM_SPACING
    across = np.array([-1.0, -1.0, 2.0]) * PALM_SPACING * np.sqrt(3) / 6
    corners = p0[:, None] + along[None, :, None] * u + across[None, :, None] * tangent[:, None]

    def triangle(points, normals, rows):
        """Three surface points exactly 25 mm apart, centred on the site (in its tangent
        plane), the edge from the second to the first along L_p."""
        centre = points.mean(axis=1)
        gaps = [np.linalg.norm(points[:, i] - points[:, j], axis=-1) - PALM_SPACING
                for i, j in combinations(range(3), 2)]
        offset = centre - p0[rows]
        return np.stack(gaps + [offset @ u, np.sum(offset * tangent[rows], -1),
                                np.sum((points[:, 0] - points[:, 1]) * tangent[rows], -1)],
                        axis=-1) / size

    def projection(points, normals, rows):
        return ((points - corners[rows]) / size).reshape(len(points), -1)

    # Project the flat triangle's corners on the surface, then make the spacing exact.
    start = _nearest_sample(model, corners, np.repeat(n0[:, None], 3, axis=1))
    start, _ = _refine(model, start, projection)
    palm_params, palm_costs = _refine(model, start, triangle)
    palm_points, palm_normals = _evaluate(model, palm_params)
    # Fingertip targets: normals turned by -120° (F1, F2) and +120° (F3) about L_p.
    turns = rotation_matrix(np.broadcast_to(u, (3, 3)), [-2 * np.pi / 3, -2 * np.pi / 3,
                                                         2 * np.pi / 3])
    targets_n = np.stack([n0 @ turn.T for turn in turns], axis=1)       # (S, 3, 3)
    levels = ((p0 - model.center) @ u)[:, None] + np.array([-0.5, 0.5, 0.0]) * hand_width

    def fingertip(points, normals, rows):
        level = ((points - model.center) @ u - levels[rows]) / size
        return np.concatenate([(normals - targets_n[rows]).reshape(len(points), -1), level],
                              axis=-1)

    start = model.params[np.argmin(
        np.linalg.norm(model.normals[None, None] - targets_n[:, :, None], axis=-1)
        + np.abs(height[None, None] - levels[..., None]) / size, axis=-1)]
    finger_params, finger_costs = _refine(model, start, fingertip)
    found: list[GraspCandidate] = []
    for k in range(len(sites)):
        if palm_costs[k] > TOLERANCE:
            continue
        # Where no surface point has the ±120° normals (a box's faces meet at 90°), the
        # nearest samples stand in: the fingers land where they close (grasping.wrap).
        exact = finger_costs[k] <= TOLERANCE
        finger = finger_params[k] if exact else start[k]
        if np.max(np.abs(palm_normals[k] @ u)) > 1e-3:
            continue
        plane = plane_through(*palm_points[k])             # π1 = x1 ∧ x2 ∧ x3 ∧ e∞
        normal = plane.normal if plane.normal @ n0[k] > 0 else -plane.normal
        palm = PalmContact(palm_points[k].mean(axis=0), normal, palm_points[k],
                           palm_params[k], palm_normals[k],
                           *_bulge(model, palm_params[k], palm_points[k], normal))
        contacts, normals = _evaluate(model, finger)
        forces = _balance(model, np.vstack([contacts, palm.points]),
                          np.vstack([normals, palm.normals]))
        candidate = _candidate(model, 2, finger, forces[:3], friction, palm,
                               palm_forces=forces[3:])
        if not (exact and reach.problems(candidate.contacts)) and not any(
                _equivalent(model, candidate.contacts, other.contacts) for other in found):
            found.append(candidate)
    if found:
        return found, ""
    return [], ("no palm site with three points 25 mm apart whose normals are parallel to π_b "
                "(eq. 48), clear of the support and, where the surface has ±120° fingertip "
                "points, with them within the hand's reach")
