"""Levenberg-Marquardt in motors: a step ξ = (ω, v) on the Huber-weighted outline
residuals, and the pose updated in the algebra, M ← exp(-½ (ω I_e + v∧e∞)) M (eqs.
17-19); and the probe that restarts a fit from either side along its weakest direction."""

import numpy as np

from ...cga import Motor, normalize_motor, to_matrix, twist_motor
from ...objects import Symmetry
from ..compiled import compiled
from .config import EstimatorConfig
from .residuals import Fit, FitOptions, OutlineResiduals, normal_equations
from .views import View


@compiled
def unit_twists(axes: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Unit twists (k, 6), (a, c × a) / |(a, c × a)|, of the turns about unit axes a
    (k, 3) through the point c (3,).

    Raises
    ------
    ValueError
        For axes not (k, 3) or a centre not (3,).
    """
    if axes.shape[1] != 3 or centre.shape[0] != 3:
        raise ValueError("unit_twists: axes must be (k, 3) and the centre (3,)")
    twists = np.empty((len(axes), 6))
    for k in range(len(axes)):
        a0, a1, a2 = axes[k, 0], axes[k, 1], axes[k, 2]
        twist = (a0, a1, a2, centre[1] * a2 - centre[2] * a1, centre[2] * a0 - centre[0] * a2,
                 centre[0] * a1 - centre[1] * a0)
        norm = 0.0
        for c in range(6):
            norm += twist[c] * twist[c]
        norm = np.sqrt(norm)
        for c in range(6):
            twists[k, c] = twist[c] / norm
    return twists


@compiled
def stiffened(H: np.ndarray, twists: np.ndarray) -> np.ndarray:
    """H (6x6) plus its trace times t tᵀ for each unit twist t of ``twists`` (k, 6), in
    turn (each trace is that of the sum so far).

    Raises
    ------
    ValueError
        For H not 6x6 or twists not (k, 6).
    """
    if H.shape[0] != 6 or H.shape[1] != 6 or twists.shape[1] != 6:
        raise ValueError("stiffened: H must be 6x6 and the twists (k, 6)")
    H = H.astype(np.float64)                               # a copy, in floats
    for k in range(len(twists)):
        trace = 0.0
        for i in range(6):
            trace += H[i, i]
        for i in range(6):
            for j in range(6):
                H[i, j] += trace * (twists[k, i] * twists[k, j])
    return H


class Solver:
    """Refines a pose motor (object in the rig frame) against two views.

    Parameters
    ----------
    residuals : OutlineResiduals
    symmetry : Symmetry
        The object's: the turns it leaves unseen get no step.
    config : EstimatorConfig
    """

    def __init__(self, residuals: OutlineResiduals, symmetry: Symmetry,
                 config: EstimatorConfig) -> None:
        self.residuals = residuals
        self.symmetry = symmetry
        self.config = config

    def symmetry_twists(self, M: Motor) -> np.ndarray:
        """Unit twists (k, 6) in the rig frame of the turns the object's symmetry leaves
        unseen (:meth:`~drake_grasp.objects.Symmetry.unseen_axes`), at pose M."""
        if not self.symmetry.continuous:
            return np.zeros((0, 6))
        T = to_matrix(M)
        centre = T[:3, :3] @ self.symmetry.center + T[:3, 3]
        return unit_twists(self.symmetry.unseen_axes(T[:3, :3]), centre)

    def hold_unseen(self, H: np.ndarray, M: Motor) -> np.ndarray:
        """The Gauss-Newton matrix H (6x6, twists in the rig frame) stiffened by its
        trace along each turn the object's symmetry leaves unseen at M, so that those
        get no step (a faceted model would otherwise wander along them from facet to
        facet)."""
        if not self.symmetry.continuous:               # nothing to hold: H itself
            return H
        return stiffened(H, self.symmetry_twists(M))

    def refine(self, M: Motor, views: list[View], iterations: int, options: FitOptions,
               checked: bool = True) -> tuple[Motor, int, Fit]:
        """Levenberg-Marquardt on the Huber-weighted residuals from M. ``checked=False``
        takes every Gauss-Newton step without testing that it lowers the cost (the first,
        coarse stage of a cold start, which only ranks its starts). Returns (motor,
        iterations, fit)."""
        config, evaluate = self.config, self.residuals.evaluate
        fit = evaluate(M, views, options)
        damping = 1e-3
        done = 0
        for done in range(1, iterations + 1):
            if fit.visible < 6:
                break
            assert fit.jacobian is not None                   # evaluated with its Jacobian
            H, g = normal_equations(fit.jacobian, fit.errors, config.huber_px)
            scale = np.diag(H) + 1e-12 * np.trace(H) + 1e-30
            H = self.hold_unseen(H, M)
            if not checked:
                step = -np.linalg.solve(H + damping * np.diag(scale), g)
                M = normalize_motor(twist_motor(step) * M)
                fit = evaluate(M, views, options)
                continue
            for _ in range(config.max_rejections):
                step = -np.linalg.solve(H + damping * np.diag(scale), g)
                trial = normalize_motor(twist_motor(step) * M)
                trial_cost = evaluate(trial, views, options, jacobian=False,
                                      frozen=fit.samples).cost
                if trial_cost <= fit.cost:
                    gain = fit.cost - trial_cost
                    reuse = None if done % config.renewal == 0 else fit
                    M, fit = trial, evaluate(trial, views, options, reuse=reuse)
                    damping = max(damping / 10, 1e-7)
                    break
                damping *= 10
            else:
                break                           # no step lowers the cost: converged
            small = (np.linalg.norm(step[:3]) < config.step_rad
                     and np.linalg.norm(step[3:]) < config.step_m)
            if small or gain < config.settled * fit.cost:
                break
        return M, done, fit

    def probe(self, M: Motor, fit: Fit, views: list[View]) -> tuple[Motor, Fit, int]:
        """Restart from either side of M along the direction the fit pins least.

        Near a cap seen edge-on, the contour generator jumps between the cap's two rim
        arcs as the tilt changes, which leaves shallow false minima a degree or so from
        the true one. The step is sized to move the outline by 1 px RMS. Returns the
        best (motor, fit) and the iterations spent."""
        J = fit.jacobian
        if J is None or len(J) < 6:
            return M, fit, 0
        H = self.hold_unseen(J.T @ J, M)
        values, vectors = np.linalg.eigh(H)
        step = vectors[:, 0] * np.sqrt(len(J) / max(values[0], 1e-12))
        best, spent = (M, fit), 0
        full = FitOptions(consistency=True)
        for sign in (1.0, -1.0):
            start = normalize_motor(twist_motor(sign * step) * M)
            candidate, n, candidate_fit = self.refine(start, views, self.config.max_iterations,
                                                      full)
            spent += n
            if candidate_fit.cost < best[1].cost:
                best = (candidate, candidate_fit)
        return best[0], best[1], spent


__all__ = ["Solver"]
