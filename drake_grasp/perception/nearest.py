"""The nearest of a set of image points to each of many others, within a reach (px).

The fits pair each pixel next to a mask's outline with the nearest outline sample of
the model when one is within a few pixels (the consistency of
:mod:`.estimation.residuals`, the mismatch of :mod:`.estimation.assessment`); pixels
with none are left out. A grid of cells at least one reach wide, compiled with Numba,
answers that faster than building and querying a k-d tree (``scipy.spatial.cKDTree``;
``benchmarks/bench_kernels.py``): only the 3 x 3 cells round a pixel can hold a point
within the reach.
"""

import numpy as np

from .compiled import compiled

#: The most cells of the grid; beyond it the cells widen.
_MAX_CELLS = 65536


def nearest_within(points: np.ndarray, queries: np.ndarray, reach: float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """For each of ``queries`` (M, 2), the nearest of ``points`` (N, 2) closer than
    ``reach`` (> 0).

    Returns
    -------
    (index, distance) : ((M,) int, (M,) float)
        The nearest point's index and its distance, or -1 and inf where none is closer
        than ``reach`` (its squared distance under reach²). Of points at the same
        distance, the first (a k-d tree may pick another).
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


@compiled
def _nearest_within(points: np.ndarray, queries: np.ndarray, reach: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`nearest_within`, compiled."""
    index = np.full(len(queries), -1, dtype=np.intp)
    distance = np.full(len(queries), np.inf)
    if len(points) == 0:
        return index, distance
    u0, v0 = points[:, 0].min(), points[:, 1].min()
    width, height = points[:, 0].max() - u0, points[:, 1].max() - v0
    # Cells a reach wide (a whole image's points make some 34 000 of them), or wider
    # where the points spread farther (a pose that puts some near the camera's plane).
    cell = max(reach, np.sqrt((width + reach) * (height + reach) / _MAX_CELLS),
               (width + height + reach) / _MAX_CELLS)
    columns, rows = int(width / cell) + 1, int(height / cell) + 1
    # The points sorted by cell (a counting sort): cell c holds order[start[c]:start[c + 1]].
    cell_of = np.empty(len(points), dtype=np.intp)
    start = np.zeros(columns * rows + 1, dtype=np.intp)
    for k in range(len(points)):
        cell_of[k] = (min(int((points[k, 1] - v0) / cell), rows - 1) * columns
                      + min(int((points[k, 0] - u0) / cell), columns - 1))
        start[cell_of[k] + 1] += 1
    for c in range(columns * rows):
        start[c + 1] += start[c]
    order = np.empty(len(points), dtype=np.intp)
    filled = start[:-1].copy()
    for k in range(len(points)):
        order[filled[cell_of[k]]] = k
        filled[cell_of[k]] += 1
    for q in range(len(queries)):
        x, y = (queries[q, 0] - u0) / cell, (queries[q, 1] - v0) / cell
        if not (-1.0 <= x < columns + 1.0 and -1.0 <= y < rows + 1.0):
            continue                           # beyond the cells next to the grid
        cu, cv = int(np.floor(x)), int(np.floor(y))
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


def neighbour_spacing(points: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """The second smallest distance from each of ``queries`` (M, 2) to ``points`` (N, 2,
    N >= 2), as a k-d tree's query with k=2 gives it. For queries that are some of the
    points, as both callers' are, it is each one's distance to its nearest neighbour
    among the others: how far apart a model's outline samples lie. One pass over the
    points a query, which for a few hundred points is several times faster than building
    a k-d tree (``benchmarks/bench_kernels.py``)."""
    points = np.ascontiguousarray(points, dtype=float)
    queries = np.ascontiguousarray(queries, dtype=float)
    if points.ndim != 2 or points.shape[1] != 2 or queries.ndim != 2 or queries.shape[1] != 2:
        raise ValueError(f"points and queries must be (N, 2); got {points.shape} and "
                         f"{queries.shape}")
    if len(points) < 2:
        raise ValueError(f"points must hold at least 2; got {len(points)}")
    return _neighbour_spacing(points, queries)


@compiled
def _neighbour_spacing(points: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """:func:`neighbour_spacing`, compiled."""
    out = np.empty(len(queries))
    for q in range(len(queries)):
        first = second = np.inf
        for k in range(len(points)):
            du, dv = points[k, 0] - queries[q, 0], points[k, 1] - queries[q, 1]
            squared = du * du + dv * dv
            if squared < first:
                first, second = squared, first
            elif squared < second:
                second = squared
        out[q] = np.sqrt(second)
    return out


__all__ = ["nearest_within", "neighbour_spacing"]
