"""The estimators' compiled inner loops beside numpy and SciPy doing the same work.

Each kernel drake-grasp compiles with Numba (or labels on a smaller image) is timed on
the inputs it meets while tracking or cold-starting a library object, seen by the rig
at a seeded pose, beside a peer in the same run:

  crossings         the 200 correspondence lines of the outline in the left camera, on
                    its label mask, 10 px each side; the peer samples every line's
                    profile at once in numpy (bilinear gathers, then regula falsi)
  contour           the contour generator of the mesh from the camera; the peer tests
                    every face and edge in numpy
  outline tangents  200 contour samples' oriented edge directions; numpy peer
  signed distance   the 200 outline points' bilinear samples of the field and its
                    gradient; numpy peer
  nearest within    the nearest of the 200 outline points within 3 px of each of the
                    mask's outline pixels; the peer builds and queries
                    scipy.spatial.cKDTree
  colour mask       segment_by_color of the noisy colour image (Gaussian noise of 2 of
                    255); the peer labels the components of the whole image instead of
                    the box round the pixels in range
  camera's samples  the contour fit's pass over one camera (OutlineResiduals.seen): the
                    contour samples it sees, their signed distances, Jacobian rows and
                    outline normals; the peer projects, tests, samples and differentiates
                    them in numpy
  mask side         the contour fit's mask-side terms of those samples and the mask's
                    outline pixels paired with them; numpy peer
  line terms        the 200 lines' crossings, Jacobian rows and mask-side terms at the
                    finest scale (lines._line_terms); the peer is numpy's crossings
                    above, the rows and the side terms in numpy
  spacing           the outline points' median spacing, from every 6th of them
                    (nearest.neighbour_spacing); the peer builds and queries
                    scipy.spatial.cKDTree with k=2
  Huber cost        the Huber loss summed over the camera's samples' residuals
                    (residuals.huber_sum); numpy peer
  normal equations  the reweighted Gauss-Newton system Jᵀ W J, Jᵀ W r of those
                    residuals and rows (residuals.normal_equations); the peer weighs
                    and multiplies in numpy
  unseen hold       the Gauss-Newton matrix stiffened along the turn the object's
                    symmetry leaves unseen (Solver.hold_unseen, with its twist); the
                    peer builds the twist and adds it in numpy

Every pair's results are checked equal (the same indices and infinities, and finite
values to 1e-12 of the largest of them: the two sum in different orders) before they
are timed. The compile itself is paid once per machine: Numba caches the machine code
beside the modules (or in NUMBA_CACHE_DIR). `first calls` times a fresh process's first
cold start and first tracked fit of the bottle twice, with an empty cache directory and
then with the cache that run left.

Prints a table (median µs per call and the peer's over ours) and writes
benchmarks/results/kernels.json: the figures behind writing these loops ourselves
rather than leaving them to numpy and SciPy (issue 20).
"""

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import cKDTree

from report import median_seconds, write_report

from drake_grasp.cga import from_matrix, to_matrix
from drake_grasp.objects import make_object
from drake_grasp.objects.sdf import DEFAULT_COLOR
from drake_grasp.perception import StereoRigParams, segment_by_color, segment_by_label
from drake_grasp.perception import PoseEstimator
from drake_grasp.perception.distance import SignedDistance
from drake_grasp.perception.estimation.lines import (_FALSI_STEPS, _SAMPLES_PER_SIDE,
                                                     _line_terms, crossings)
from drake_grasp.perception.estimation.residuals import huber_sum, normal_equations
from drake_grasp.perception.estimation.views import outline_pixels, views_of
from drake_grasp.perception.nearest import nearest_within, neighbour_spacing
from drake_grasp.perception.poses import random_pose_in_view
from drake_grasp.perception.render import StereoRenderer
from drake_grasp.perception.viewpoints import exact_outline

RESULTS = Path(__file__).parent / "results" / "kernels.json"


def numpy_bilinear(image, u, v, layer):
    h, w = image.shape[-2:]
    u, v = np.clip(u, 0.0, w - 1.000001), np.clip(v, 0.0, h - 1.000001)
    i, j = u.astype(np.intp), v.astype(np.intp)
    fu, fv = u - i, v - j
    flat = image.ravel()
    index = (layer * h + j) * w + i
    top = flat[index] + fu * (flat[index + 1] - flat[index].astype(float))
    bottom = flat[index + w] + fu * (flat[index + w + 1] - flat[index + w].astype(float))
    return top + fv * (bottom - top)


def numpy_crossings(masks, u, v, nu, nv, layer, half_length):
    step = max(1.0, half_length / _SAMPLES_PER_SIDE)
    count = int(np.ceil(half_length / step))
    offsets = step * np.arange(-count, count + 1)
    values = numpy_bilinear(masks, u[:, None] + offsets * nu[:, None],
                            v[:, None] + offsets * nv[:, None], layer[:, None])
    high = values >= 0.5
    crossing = high[:, :-1] & ~high[:, 1:]
    gap = np.where(crossing, np.abs(np.arange(2 * count) - (count - 0.5)), np.inf)
    j = np.argmin(gap, axis=1)
    found = np.flatnonzero(np.isfinite(gap[np.arange(len(j)), j]))
    j = j[found]
    u, v, nu, nv, layer = u[found], v[found], nu[found], nv[found], layer[found]
    low, high_end = offsets[j], offsets[j] + step
    a, c = values[found, j], values[found, j + 1]
    for _ in range(_FALSI_STEPS):
        edge = low + (a - 0.5) / np.maximum(a - c, 1e-12) * (high_end - low)
        value = numpy_bilinear(masks, u + edge * nu, v + edge * nv, layer)
        above = value >= 0.5
        low, a = np.where(above, edge, low), np.where(above, value, a)
        high_end, c = np.where(above, high_end, edge), np.where(above, c, value)
    return found, low + (a - 0.5) / np.maximum(a - c, 1e-12) * (high_end - low)


def numpy_contour(model, camera):
    facing = model.face_normals @ camera > model.face_offsets
    faces_facing = facing[model.edge_faces]
    silhouette = (faces_facing[:, 0] != faces_facing[:, 1]) | (model.edge_faces[:, 0]
                                                               == model.edge_faces[:, 1])
    samples = np.flatnonzero(silhouette[model.sample_edges])
    edges = model.sample_edges[samples]
    return samples, model.edge_thirds[edges, np.where(faces_facing[edges, 0], 0, 1)]


def numpy_tangents(model, samples, front, camera):
    edges = model.edge_vertices[model.sample_edges[samples]]
    points = model.points[samples]
    tangent = model.vertices[edges[:, 1]] - model.vertices[edges[:, 0]]
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.cross(tangent, points - camera)
    tangent[np.sum((model.vertices[front] - points) * normal, axis=1) > 0] *= -1
    return tangent


def numpy_sample(distance, uv):
    """SignedDistance.sample in numpy, on the same table of the field and its gradient."""
    x, y = uv[:, 0] - distance.u0, uv[:, 1] - distance.v0
    h, w = distance.shape
    cx, cy = np.clip(x, 0, w - 1.000001), np.clip(y, 0, h - 1.000001)
    i, j = cx.astype(int), cy.astype(int)
    fx, fy = (cx - i)[:, None], (cy - j)[:, None]
    index = j * w + i
    table = distance.table
    top = table[index] * (1 - fx) + table[index + 1] * fx
    bottom = table[index + w] * (1 - fx) + table[index + w + 1] * fx
    out = top * (1 - fy) + bottom * fy
    value, gradient = out[:, 0].copy(), out[:, 1:].copy()
    dx, dy = x - cx, y - cy
    beyond = np.hypot(dx, dy)
    far = beyond > 1e-6
    value[far] += beyond[far]
    gradient[far] = np.stack([dx[far], dy[far]], axis=1) / beyond[far, None]
    return value, gradient


def numpy_rows(direction, points, local, focal):
    """The pinhole Jacobian along pixel directions, times [P × a, a], in numpy."""
    z = local[:, 2]
    a = np.stack([direction[:, 0] * focal / z, direction[:, 1] * focal / z,
                  -(direction[:, 0] * local[:, 0] + direction[:, 1] * local[:, 1]) * focal
                  / z**2], axis=1)
    return np.hstack([np.cross(points, a), a])


def numpy_seen(model, rig, view, samples, front, T, border):
    """OutlineResiduals.seen in numpy (no hidden pixels): the fields it compares."""
    def project(points_O):
        points = points_O @ T[:3, :3].T + T[:3, 3]
        local = points - [view.offset, 0.0, 0.0]
        uv = rig.focal * local[:, :2] / local[:, 2:3] + rig.principal_point
        return uv, points, local

    uv, points, local = project(model.points[samples])
    inside = np.flatnonzero((local[:, 2] > 1e-3) & np.all(uv >= border, axis=1)
                            & (uv[:, 0] <= rig.width - 1 - border)
                            & (uv[:, 1] <= rig.height - 1 - border))
    uv, points, local = uv[inside], points[inside], local[inside]
    value, gradient = numpy_sample(view.distance, uv)
    ends = model.edge_vertices[model.sample_edges[samples[inside]]]
    a, b, c = (project(model.vertices[k])[0] for k in (ends[:, 0], ends[:, 1], front[inside]))
    normal = np.stack([b[:, 1] - a[:, 1], a[:, 0] - b[:, 0]], axis=1)
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
    normal *= np.where(np.sum((c - a) * normal, axis=1) > 0, -1.0, 1.0)[:, None]
    return inside, value, numpy_rows(gradient, points, local, rig.focal), uv, normal


def numpy_side(pixel, index, pixels, sides, seen, focal, weight):
    """OutlineResiduals.consistency's terms of given pairs, in numpy."""
    signed = np.sum(seen.normals[index] * (pixels[pixel] - seen.uv[index]), axis=1)
    wrong = sides[pixel] * signed > 0
    i = index[wrong]
    rows = numpy_rows(seen.normals[i], seen.points[i], seen.local[i], focal)
    return weight * (sides[pixel] * signed)[wrong], -weight * sides[pixel][wrong, None] * rows


def numpy_line_terms(masks, u, v, nu, nv, layer, points, local, focal, weight):
    """lines._line_terms in numpy (no bias): crossings, rows, errors and Jacobian."""
    found, edge = numpy_crossings(masks, u, v, nu, nv, layer, 5.0)
    u, v, nu, nv, layer = u[found], v[found], nu[found], nv[found], layer[found]
    rows = numpy_rows(np.stack([nu, nv], axis=1), points[found], local[found], focal)
    errors, jacobian = [-edge], [rows]
    h, w = masks.shape[1:]
    for along in (-0.5, 0.5):
        pu = np.clip(np.round(u + (edge + along) * nu).astype(np.intp), 0, w - 1)
        pv = np.clip(np.round(v + (edge + along) * nv).astype(np.intp), 0, h - 1)
        side = np.where(masks[layer, pv, pu] > 0, 1.0, -1.0)
        signed = side * ((pu - u) * nu + (pv - v) * nv)
        wrong = signed > 0
        errors.append(weight * signed[wrong])
        jacobian.append(-weight * side[wrong, None] * rows[wrong])
    return found, edge, rows, np.concatenate(errors), np.concatenate(jacobian)


def seen_fields(seen):
    """The fields of OutlineResiduals.seen that numpy_seen gives."""
    return seen.positions, seen.value, seen.rows, seen.uv, seen.normals


def numpy_huber_sum(r, delta):
    a = np.abs(r)
    return np.sum(np.where(a <= delta, 0.5 * r * r, delta * (a - 0.5 * delta)))


def numpy_normal_equations(J, r, delta):
    a = np.abs(r)
    JW = J * np.where(a <= delta, 1.0, delta / np.maximum(a, 1e-12))[:, None]
    return J.T @ JW, JW.T @ r


def numpy_hold(symmetry, H, M):
    T = to_matrix(M)
    axes = symmetry.unseen_axes(T[:3, :3])
    centre = T[:3, :3] @ symmetry.center + T[:3, 3]
    twists = np.concatenate([axes, np.cross(centre, axes)], axis=1)
    for twist in twists / np.linalg.norm(twists, axis=1, keepdims=True):
        H = H + np.trace(H) * np.outer(twist, twist)
    return H


def tree_spacing(points, queries):
    return cKDTree(points).query(queries, k=2)[0][:, 1]


def tree_nearest(points, queries, reach):
    distance, index = cKDTree(points).query(queries)
    near = distance < reach
    return np.where(near, index, -1), np.where(near, distance, np.inf)


def whole_image_labels(image):
    """segment_by_color's steps (its default tolerances) with the components of the
    whole image labelled."""
    hsv = cv2.cvtColor(cv2.cvtColor(image, cv2.COLOR_RGBA2RGB), cv2.COLOR_RGB2HSV)
    reference = int(cv2.cvtColor(np.array([[np.array(DEFAULT_COLOR[:3]) * 255]],
                                          dtype=np.uint8), cv2.COLOR_RGB2HSV)[0, 0, 0])
    mask = cv2.inRange(hsv, (max(reference - 10, 0), 70, 60), (min(reference + 10, 179), 255, 255))
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE,
                            cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3)))
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return labels == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))


FIRST_CALLS = """
import time
import numpy as np
from drake_grasp.objects import make_object
from drake_grasp.perception import PoseEstimator, StereoRigParams, segment_by_label
from drake_grasp.perception.poses import perturb, random_pose_in_view
from drake_grasp.perception.render import StereoRenderer
rig, rng = StereoRigParams(), np.random.default_rng(0)
obj = make_object("bottle")
estimator = PoseEstimator(obj, rig)
estimator.lines
T = random_pose_in_view(rng, estimator.model, rig)
images = StereoRenderer(obj, rig).render(T, color=False)
masks = [segment_by_label(images.label_left, images.object_label),
         segment_by_label(images.label_right, images.object_label)]
start = time.perf_counter()
estimator.estimate(*masks)
cold = time.perf_counter() - start
estimator.estimate(*masks, initial=perturb(rng, T))
print(cold, time.perf_counter() - start - cold)
"""


def first_calls():
    """(cold start s, tracked fit s) of a fresh process, with an empty Numba cache and
    then with the one it left."""
    out = []
    with tempfile.TemporaryDirectory() as cache:
        for _ in range(2):
            run = subprocess.run([sys.executable, "-c", FIRST_CALLS], capture_output=True,
                                 text=True, check=True,
                                 env={**os.environ, "NUMBA_CACHE_DIR": cache})
            out.append([float(x) for x in run.stdout.split()])
    return out


def same(a, b):
    """Whether ours (a) equals the peer's (b): the same shapes, integers and infinities
    exactly, finite values to 1e-12 of the largest finite one."""
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b)
                and all(same(x, y) for x, y in zip(a, b)))
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False
    if b.dtype.kind != "f":
        return bool(np.array_equal(a, b))
    finite = np.isfinite(b)
    if not (np.array_equal(finite, np.isfinite(a))
            and np.array_equal(a[~finite], b[~finite], equal_nan=True)):
        return False
    scale = float(np.abs(b[finite]).max()) if finite.any() else 1.0
    return bool(np.allclose(a[finite], b[finite], rtol=0, atol=1e-12 * max(scale, 1.0)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--output", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    rig = StereoRigParams()
    rng = np.random.default_rng(args.seed)
    rows = []
    for kind in ("cylinder", "bottle"):
        obj = make_object(kind)
        estimator = PoseEstimator(obj, rig)
        model, lines = estimator.model, estimator.lines
        T_WO = random_pose_in_view(rng, model, rig)
        images = StereoRenderer(obj, rig).render(T_WO, color=True)
        masks = [segment_by_label(images.label_left, images.object_label),
                 segment_by_label(images.label_right, images.object_label)]
        T = np.linalg.solve(rig.T_WR, T_WO)
        (camera, project), _ = lines.seen_from(T)
        samples, front = model.contour(camera)
        hidden = None if model.convex else lines.interior(from_matrix(T))[0]
        points, _ = exact_outline(model, lines.viewpoints, camera, 200, project, hidden)
        uv = project(points)
        normal = rng.normal(size=uv.shape)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        stacked = np.stack(masks).astype(np.uint8)
        layer = np.zeros(len(uv), dtype=np.intp)
        pixels, _ = outline_pixels(masks[0], None, 2.0)
        distance = SignedDistance(masks[0])
        noisy = images.color_left.astype(float)
        noisy[..., :3] += rng.normal(0.0, 2.0, noisy[..., :3].shape)
        noisy = np.clip(np.round(noisy), 0, 255).astype(np.uint8)
        thinned = np.linspace(0, len(samples) - 1, min(200, len(samples))).round().astype(int)
        residuals, config = estimator.residuals, estimator.config
        view = views_of(rig, masks, [None, None], config.border_px)[0]
        seen = residuals.seen(T, view, samples, front, True, True)
        pairs = nearest_within(seen.uv, view.outline_pixels, config.consistency_reach)[0]
        pixel = np.flatnonzero(pairs >= 0)
        index = pairs[pixel]
        local = points @ T[:3, :3].T + T[:3, 3]
        gauss_newton = seen.rows.T @ seen.rows
        M = from_matrix(T)
        inward = -normal           # lines from outside the mask, as a tracker's often are
        line_inputs = (stacked, uv[:, 0], uv[:, 1], inward[:, 0], inward[:, 1], layer)
        cases = [
            ("crossings", lambda: crossings(stacked, uv[:, 0], uv[:, 1], normal[:, 0],
                                            normal[:, 1], layer, 10.0),
             lambda: numpy_crossings(stacked, uv[:, 0], uv[:, 1], normal[:, 0],
                                     normal[:, 1], layer, 10.0)),
            ("contour", lambda: model.contour(camera), lambda: numpy_contour(model, camera)),
            ("outline tangents",
             lambda: model.outline_tangents(samples[thinned], front[thinned], camera),
             lambda: numpy_tangents(model, samples[thinned], front[thinned], camera)),
            ("signed distance", lambda: distance.sample(uv), lambda: numpy_sample(distance, uv)),
            ("nearest within", lambda: nearest_within(uv, pixels, 3.0),
             lambda: tree_nearest(uv, pixels, 3.0)),
            ("colour mask", lambda: segment_by_color(noisy), lambda: whole_image_labels(noisy)),
            ("camera's samples",
             lambda: seen_fields(residuals.seen(T, view, samples, front, True, True)),
             lambda: numpy_seen(model, rig, view, samples, front, T, config.border_px)),
            ("mask side",
             lambda: residuals.consistency(view, samples[seen.positions], seen, True,
                                           (pixel, samples[seen.positions][index]))[:2],
             lambda: numpy_side(pixel, index, view.outline_pixels, view.outline_sides, seen,
                                rig.focal, config.consistency_weight)),
            ("line terms",
             lambda: _line_terms(*line_inputs, 5.0, local, local, local[:, 2].copy(),
                                 np.zeros((len(uv), 0)), rig.focal, config.consistency_weight),
             lambda: numpy_line_terms(*line_inputs, local, local, rig.focal,
                                      config.consistency_weight)),
            ("spacing", lambda: np.median(neighbour_spacing(uv, uv[::6])),
             lambda: np.median(tree_spacing(uv, uv[::6]))),
            ("Huber cost", lambda: huber_sum(seen.value, config.huber_px),
             lambda: numpy_huber_sum(seen.value, config.huber_px)),
            ("normal equations",
             lambda: normal_equations(seen.rows, seen.value, config.huber_px),
             lambda: numpy_normal_equations(seen.rows, seen.value, config.huber_px)),
            ("unseen hold", lambda: estimator.solver.hold_unseen(gauss_newton, M),
             lambda: numpy_hold(obj.symmetry, gauss_newton, M)),
        ]
        for name, ours, peer in cases:
            equal = same(ours(), peer())
            ours_s = median_seconds(ours, args.repeats)
            peer_s = median_seconds(peer, args.repeats)
            rows.append({"object": kind, "kernel": name, "equal": equal,
                         "ours_us": 1e6 * ours_s, "peer_us": 1e6 * peer_s,
                         "ratio": peer_s / ours_s})
    print(f"\n{'object':<10}{'kernel':<18}{'equal':>6}{'ours µs':>10}{'peer µs':>10}"
          f"{'peer/ours':>11}")
    for row in rows:
        print(f"{row['object']:<10}{row['kernel']:<18}{str(row['equal']):>6}"
              f"{row['ours_us']:>10.1f}{row['peer_us']:>10.1f}{row['ratio']:>11.1f}")
    (empty_cold, empty_track), (cached_cold, cached_track) = first_calls()
    print(f"\nfirst calls in a fresh process (bottle): cold start {empty_cold:.2f} s and "
          f"tracked fit {empty_track:.2f} s with an empty Numba cache; {cached_cold:.2f} s "
          f"and {cached_track:.3f} s with the cache it left")
    targets = [(f"{r['object']} {r['kernel']}: equal to its peer and faster", "peer/ours > 1",
                round(r["ratio"], 2), r["equal"] and r["ratio"] > 1) for r in rows]
    return write_report(args.output, "kernels", targets, seed=args.seed, rows=rows,
                        first_calls_s={"empty_cache": {"cold_start": empty_cold,
                                                       "tracked": empty_track},
                                       "cached": {"cold_start": cached_cold,
                                                  "tracked": cached_track}})


if __name__ == "__main__":
    raise SystemExit(main())
