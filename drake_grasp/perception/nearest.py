"""The nearest of a set of image points to each of many others, within a reach (px).

The fits pair each pixel next to a mask's outline with the nearest outline sample of
the model when one is within a few pixels (the consistency of
:mod:`.estimation.residuals`, the mismatch of :mod:`.estimation.assessment`); pixels
with none are left out. A grid of cells one reach wide, compiled with Numba, answers
that in a tenth of the time of building and querying a k-d tree
(``scipy.spatial.cKDTree``; docs/results.md): only the 3 x 3 cells round a pixel can
hold a point within the reach.
"""

import numpy as np
from numba import njit


def nearest_within(points: np.ndarray, queries: np.ndarray, reach: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """For each of ``queries`` (M, 2), the nearest of ``points`` (N, 2) closer than
    ``reach`` (> 0).

    Returns
    -------
    (index, distance) : ((M,) int, (M,) float)
        The nearest point's index and its distance, or -1 and inf where none is closer
        than ``reach``. Of points at the same distance, the first.
    """
    points = np.ascontiguousarray(points, dtype=float)
    queries = np.ascontiguousarray(queries, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or queries.ndim != 2 or queries.shape[1] != 2:
        raise ValueError(f"points and queries must be (N, 2); got {points.shape} and "
                         f"{queries.shape}")
    if not reach > 0:
        raise ValueError(f"reach must be > 0 px; got {reach!r}")
    if not (np.all(np.isfinite(points)) and np.all(np.isfinite(queries))):
        raise ValueError("points and queries must be finite")
    return _nearest_within(points, queries, float(reach))


@njit(cache=True, nogil=True)
def _nearest_within(points: np.ndarray, queries: np.ndarray, reach: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    index = np.full(len(queries), -1, dtype=np.intp)
    distance = np.full(len(queries), np.inf)
    if len(points) == 0:
        return index, distance
    u0, v0 = points[:, 0].min(), points[:, 1].min()
    columns = int((points[:, 0].max() - u0) / reach) + 1
    rows = int((points[:, 1].max() - v0) / reach) + 1
    # The points sorted by cell (a counting sort): cell c holds order[start[c]:start[c + 1]].
    cell = np.empty(len(points), dtype=np.intp)
    start = np.zeros(columns * rows + 1, dtype=np.intp)
    for k in range(len(points)):
        cell[k] = (int((points[k, 1] - v0) / reach) * columns
                   + int((points[k, 0] - u0) / reach))
        start[cell[k] + 1] += 1
    for c in range(columns * rows):
        start[c + 1] += start[c]
    order = np.empty(len(points), dtype=np.intp)
    filled = start[:-1].copy()
    for k in range(len(points)):
        order[filled[cell[k]]] = k
        filled[cell[k]] += 1
    for q in range(len(queries)):
        cu = int(np.floor((queries[q, 0] - u0) / reach))
        cv = int(np.floor((queries[q, 1] - v0) / reach))
        best, best_squared = -1, reach * reach
        for row in range(max(cv - 1, 0), min(cv + 2, rows)):
            for column in range(max(cu - 1, 0), min(cu + 2, columns)):
                c = row * columns + column
                for slot in range(start[c], start[c + 1]):
                    k = order[slot]
                    du, dv = points[k, 0] - queries[q, 0], points[k, 1] - queries[q, 1]
                    squared = du * du + dv * dv
                    if squared < best_squared or (squared == best_squared and best >= 0
                                                  and k < best):
                        best, best_squared = k, squared
        if best >= 0:
            index[q], distance[q] = best, np.sqrt(best_squared)
    return index, distance


__all__ = ["nearest_within"]
