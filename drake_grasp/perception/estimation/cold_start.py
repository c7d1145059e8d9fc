"""The cold start: pose hypotheses from the two masks, refined coarse to fine, and the
check that no other pose fits as well (an ambiguous view).

Hypotheses come from the masks: the triangulated centroid, and the object's main axis
along the left mask's major or minor principal line (three tilts towards the camera
each) or along the viewing ray, both ways round unless a symmetry turns the axis over,
with spins about it when the symmetry leaves them observable.
"""

from collections.abc import Callable
from dataclasses import replace

import cv2
import numpy as np

from ...cga import Motor, from_matrix, rotation_matrix, to_matrix
from ...objects import Symmetry
from ..rig import StereoRigParams
from ..silhouette import SilhouetteModel
from .assessment import Assessor, PoseEstimate
from .config import EstimatorConfig
from .residuals import FitOptions
from .solver import Solver
from .views import View


def mask_moments(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centroid (2,) and principal directions (2, 2) (columns: major, minor) of a mask."""
    m = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    centroid = np.array([m["m10"] / m["m00"], m["m01"] / m["m00"]])
    covariance = np.array([[m["mu20"], m["mu11"]], [m["mu11"], m["mu02"]]]) / m["m00"]
    values, vectors = np.linalg.eigh(covariance)
    return centroid, vectors[:, ::-1]


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3x3) taking unit vector a to unit vector b."""
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        other = np.eye(3)[np.argmin(np.abs(a))]
        return rotation_matrix(np.cross(a, other), np.pi)
    return rotation_matrix(axis, np.arctan2(s, c))


def orientation_hypotheses(symmetry: Symmetry,
                           model: SilhouetteModel) -> list[tuple[np.ndarray, list, list]]:
    """[(axis in O, spin angles about it, signs)]: the orientations to try, up to the
    object's symmetry: its distinct principal axes (its symmetry axis, for a solid of
    revolution; any one for a sphere), both ways unless the symmetry turns the axis
    over, with spins over the part of a turn the symmetry does not cover."""
    if symmetry.continuous:
        axis = symmetry.axis if symmetry.axis is not None else np.array([0.0, 0.0, 1.0])
        return [(axis, [0.0], [1.0] if symmetry.turns_over(axis) else [1.0, -1.0])]
    points = model.vertices - model.vertices.mean(axis=0)
    values, vectors = np.linalg.eigh(points.T @ points)
    distinct = [k for k in range(3)
                if all(abs(values[k] - values[j]) > 0.1 * values.max() for j in range(3) if j != k)]
    out = []
    for k in distinct or range(3):
        axis = vectors[:, k]
        period = 2 * np.pi / symmetry.order_about(axis)
        count = max(2, int(np.ceil(period / np.radians(30))))
        out.append((axis, list(np.linspace(0, period, count, endpoint=False)),
                    [1.0] if symmetry.turns_over(axis) else [1.0, -1.0]))
    return out


class ColdStart:
    """Finds the pose from the masks alone.

    Parameters
    ----------
    solver : Solver
    assessor : Assessor
    model : SilhouetteModel
    rig : StereoRigParams
    symmetry : Symmetry
    config : EstimatorConfig
    """

    def __init__(self, solver: Solver, assessor: Assessor, model: SilhouetteModel,
                 rig: StereoRigParams, symmetry: Symmetry, config: EstimatorConfig) -> None:
        self.solver = solver
        self.assessor = assessor
        self.model = model
        self.rig = rig
        self.symmetry = symmetry
        self.config = config
        self._orientations = orientation_hypotheses(symmetry, model)

    def hypotheses(self, masks: list[np.ndarray]) -> tuple[list[Motor], str]:
        """Starting motors (rig frame) from the two masks, or ([], reason)."""
        f = self.rig.focal
        cx, cy = self.rig.principal_point
        moments = [mask_moments(m) for m in masks]
        (cl, axes_l), (cr, _) = moments
        disparity = cl[0] - cr[0]
        if disparity <= 0.5:
            return [], (f"the masks do not triangulate (disparity {disparity:.2f} px): "
                        "they are not one object seen by both cameras")
        depth = f * self.rig.baseline / disparity
        centre = np.array([(cl[0] - cx) * depth / f, (0.5 * (cl[1] + cr[1]) - cy) * depth / f,
                           depth])
        view = centre / np.linalg.norm(centre)
        directions = [view]
        for k in range(2):                     # the major, then the minor image axis
            # The axis lies in the plane through the left camera and the mask's
            # principal line. The right camera's plane is within ~10° of it (a short
            # baseline), too close to pin the tilt in that plane: try three tilts.
            ray = np.array([(cl[0] - cx) / f, (cl[1] - cy) / f, 1.0])
            across = np.cross(np.cross(ray, [axes_l[0, k], axes_l[1, k], 0.0]), view)
            across /= np.linalg.norm(across)
            directions.extend(np.cos(a) * across + np.sin(a) * view
                              for a in np.radians([-45.0, 0.0, 45.0]))
        starts = []
        for axis_O, spins, signs in self._orientations:
            for d in directions:
                for sign in signs:
                    align = rotation_between(axis_O, sign * d)
                    turns = rotation_matrix(np.broadcast_to(sign * d, (len(spins), 3)), spins)
                    for turn in turns:
                        R = turn @ align
                        T = np.eye(4)
                        T[:3, :3] = R
                        T[:3, 3] = centre - R @ self.model.center
                        starts.append(from_matrix(T))
        return starts, ""

    def search(self, starts: list[Motor], views: list[View], T_WR: np.ndarray,
               thorough: bool, coarse: list | None = None,
               polish: Callable[[Motor], PoseEstimate] | None = None
               ) -> tuple[PoseEstimate, int, list]:
        """The best pose from the starting motors, coarse to fine. Returns (PoseEstimate,
        iterations, coarse): ``coarse``, the first stage's (cost, motor) pairs, can be
        passed back in to skip that stage.

        Every start: a few Gauss-Newton steps on few samples, without the outline test of
        non-convex models. The six best distinct poses (all of them if ``thorough``):
        more steps on more samples (checked steps if ``thorough``). The three best
        distinct ones: to convergence on more samples again, with the outline test. The
        best two of those, distinct: in full, with the consistency terms (the first also
        probed), and for an axial object without a turn-over symmetry the best turned
        end over end (:meth:`turned_over`). The lowest cost wins; the other makes the
        view ambiguous if it is another pose that also fits confidently, with a cost
        within ``ambiguity`` of the winner's (a bottle seen end-on: top or bottom?).

        ``polish(M)``, given, refits each of those last poses (M in the rig frame) with
        the masks' bias and judges it (:meth:`.estimator.PoseEstimator.track_lines`),
        unless the contour fit found the view ambiguous: the found one of smallest RMS
        wins, made ambiguous by another found pose whose RMS² is within ``ambiguity`` of
        its; with none found, the contour fit's verdict stands.
        """
        config, refine = self.config, self.solver.refine
        samples = config.coarse_samples
        full = FitOptions(consistency=True)
        iterations = 0
        scored = coarse
        if scored is None:
            scored = []
            for M in starts:
                M, n, fit = refine(M, views, 4, FitOptions(samples // 2, outline=False),
                                   checked=False)
                iterations += n
                scored.append((fit.cost, M))
        rescored = []
        for M in self.distinct(scored, len(starts) if thorough else 6, 20.0, 0.02):
            M, n, fit = refine(M, views, 6, FitOptions(samples, outline=False),
                               checked=thorough)
            iterations += n
            rescored.append((fit.cost, M))
        finals = []
        for M in self.distinct(rescored, 3, 20.0, 0.02):
            M, n, fit = refine(M, views, config.max_iterations if thorough else 10,
                               FitOptions(2 * samples))
            iterations += n
            finals.append((fit.cost, M))
        refined = []
        for rank, M in enumerate(self.distinct(finals, 2, 1.0, 0.002)):
            M, n, fit = refine(M, views, config.max_iterations, full)
            iterations += n
            if rank == 0:
                M, fit, probes = self.solver.probe(M, fit, views)
                iterations += probes
            refined.append((fit.cost, M, fit))
        mirror = self.turned_over(min(refined, key=lambda item: item[0])[1])
        if mirror is not None:                  # the other end towards the cameras
            M, n, fit = refine(mirror, views, config.max_iterations, full)
            iterations += n
            refined.append((fit.cost, M, fit))
        refined.sort(key=lambda item: item[0])
        refined = [item for k, item in enumerate(refined)
                   if not any(self.same_pose(item[1], other[1]) for other in refined[:k])]
        cost, M, fit = refined[0]
        result = self.assessor.assess(M, fit, views, T_WR, iterations)
        ambiguous = False
        if result.found and len(refined) > 1 and refined[1][0] <= config.ambiguity * cost \
                and not self.same_pose(refined[1][1], M):
            other = self.assessor.assess(refined[1][1], refined[1][2], views, T_WR, iterations)
            if other.found:
                ambiguous = True
                angle, distance = self.symmetry.difference(other.T_WO, result.T_WO)
                result = replace(result, found=False, reason=(
                    f"ambiguous view: a pose {np.degrees(angle):.0f} deg and "
                    f"{1e3 * distance:.0f} mm away fits as well (cost ratio "
                    f"{refined[1][0] / cost:.2f}, confidence {other.confidence:.2f})"))
        if polish is not None and not ambiguous:
            polished = [polish(M) for _, M, _ in refined]
            iterations += sum(estimate.iterations for estimate in polished)
            found = sorted((estimate for estimate in polished if estimate.found),
                           key=lambda estimate: estimate.residual_px)
            if found:
                result = replace(found[0], iterations=iterations)
                for other in found[1:]:
                    if (other.residual_px**2 <= config.ambiguity * result.residual_px**2
                            and not self.same_pose(other.M_WO, result.M_WO)):
                        angle, distance = self.symmetry.difference(other.T_WO, result.T_WO)
                        result = replace(result, found=False, reason=(
                            f"ambiguous view: a pose {np.degrees(angle):.0f} deg and "
                            f"{1e3 * distance:.0f} mm away fits as well with the masks' "
                            f"bias (RMS {other.residual_px:.2f} px against "
                            f"{result.residual_px:.2f})"))
                        break
        return result, iterations, scored

    def turned_over(self, M: Motor) -> Motor | None:
        """M turned end over end about the model's centre
        (:meth:`~drake_grasp.objects.Symmetry.turn_over`), or None when the symmetry
        already holds that turn."""
        turn = self.symmetry.turn_over(self.model.center)
        return None if turn is None else from_matrix(to_matrix(M) @ turn)

    def distinct(self, scored: list, count: int, degrees: float, metres: float) -> list[Motor]:
        """The ``count`` lowest-cost motors of (cost, motor) pairs that are distinct poses."""
        kept: list = []
        for cost, M in sorted(scored, key=lambda item: item[0]):
            if len(kept) < count and not any(self.same_pose(M, other, degrees, metres)
                                             for _, other in kept):
                kept.append((cost, M))
        return [M for _, M in kept]

    def same_pose(self, A: Motor, B: Motor, degrees: float = 1.0,
                  metres: float = 0.002) -> bool:
        """Whether motors A and B are one pose up to the symmetry (within ``degrees``
        and ``metres``)."""
        angle, distance = self.symmetry.difference(to_matrix(A), to_matrix(B))
        return bool(angle < np.radians(degrees) and distance < metres)


__all__ = ["ColdStart", "orientation_hypotheses", "mask_moments", "rotation_between"]
