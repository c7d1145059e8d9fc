"""The nearest image point within a reach, against SciPy's k-d tree."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from drake_grasp.perception.nearest import nearest_within, neighbour_spacing


@pytest.mark.parametrize("seed", range(5))
def test_the_nearest_within_the_reach_is_the_k_d_trees(seed):
    """Points clustered on a ring (an outline's samples) and pixels round it: where
    the tree's nearest point is closer than the reach, the same point at the same
    distance; elsewhere -1 and inf."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * np.pi, 300)
    points = np.stack([200 + 60 * np.cos(angle), 150 + 40 * np.sin(angle)], axis=1)
    queries = points[rng.integers(0, 300, 2000)] + rng.normal(0, 3, (2000, 2))
    queries[:100] = rng.uniform(-100, 500, (100, 2))           # some far off
    reach = rng.uniform(0.5, 6.0)
    index, distance = nearest_within(points, queries, reach)
    truth_distance, truth_index = cKDTree(points).query(queries)
    near = truth_distance < reach
    assert 0 < near.sum() < len(queries)
    np.testing.assert_array_equal(index[near], truth_index[near])
    np.testing.assert_allclose(distance[near], truth_distance[near], rtol=1e-12)
    assert np.all(index[~near] == -1) and np.all(np.isinf(distance[~near]))


def test_ties_take_the_first_point_and_no_points_find_nothing():
    points = np.array([[0.0, 1.0], [0.0, -1.0], [5.0, 5.0]])
    index, distance = nearest_within(points, np.array([[0.0, 0.0], [9.0, 9.0]]), 2.0)
    assert index.tolist() == [0, -1] and distance[0] == 1.0
    index, distance = nearest_within(np.zeros((0, 2)), np.ones((3, 2)), 2.0)
    assert index.tolist() == [-1, -1, -1] and np.all(np.isinf(distance))


@pytest.mark.parametrize("points, queries, reach, message", [
    (np.zeros((3, 3)), np.zeros((2, 2)), 1.0, "must be \\(N, 2\\)"),
    (np.zeros((3, 2)), np.zeros((2, 2)), 0.0, "reach must be > 0 px"),
    (np.full((3, 2), np.nan), np.zeros((2, 2)), 1.0, "must be finite"),
])
def test_bad_input_is_refused_by_name(points, queries, reach, message):
    with pytest.raises(ValueError, match=message):
        nearest_within(points, queries, reach)


def test_points_spread_far_still_find_their_nearest():
    """A pose that puts a few samples near the camera's plane projects them millions of
    pixels away: the cells widen (the grid keeps to 65 536 of them) and the answers stay
    the tree's; a query far beyond every cell finds nothing."""
    rng = np.random.default_rng(7)
    points = rng.uniform(0, 640, (200, 2))
    points[:3] = [[3e6, -2e6], [-5e6, 4e6], [1e7, 1e7]]
    queries = np.concatenate([points[3:] + rng.normal(0, 1, (197, 2)), [[3e6 + 0.5, -2e6],
                                                                        [-1e9, 1e9]]])
    index, distance = nearest_within(points, queries, 3.0)
    truth_distance, truth_index = cKDTree(points).query(queries)
    near = truth_distance < 3.0
    np.testing.assert_array_equal(index[near], truth_index[near])
    assert index[-2] == 0 and index[-1] == -1 and np.all(index[~near] == -1)


def test_points_along_one_axis_keep_the_grid_small():
    """Points spread 10^12 px along u alone: the cells widen along it too, so the grid
    stays within its bound (no gigabytes of cells), and the answers are the tree's."""
    points = np.stack([np.concatenate([np.arange(100.0), [1e12]]), np.zeros(101)], axis=1)
    queries = np.array([[10.2, 0.5], [1e12 + 1.0, 0.0], [5e11, 0.0]])
    index, _ = nearest_within(points, queries, 2.0)
    assert index.tolist() == [10, 100, -1]


@pytest.mark.parametrize("seed", range(3))
def test_the_spacing_of_outline_samples_is_the_k_d_trees_second_neighbour(seed):
    """An outline's samples (a ring, some of them repeated: a thinned viewpoint repeats
    its last) and every 7th of them as queries: the second smallest distance to the
    points, as a k-d tree's query with k=2 gives it (0 for a repeated point)."""
    rng = np.random.default_rng(seed)
    angle = np.sort(rng.uniform(0, 2 * np.pi, 200))
    points = np.stack([300 + 80 * np.cos(angle), 200 + 50 * np.sin(angle)], axis=1)
    points[-5:] = points[-6]
    queries = points[::7]
    expected = cKDTree(points).query(queries, k=2)[0][:, 1]
    assert np.any(expected == 0) and np.all(expected[:-1] > 0)
    np.testing.assert_allclose(neighbour_spacing(points, queries), expected, rtol=1e-12)


@pytest.mark.parametrize("points, queries, message", [
    (np.zeros((1, 2)), np.zeros((1, 2)), "at least 2"),
    (np.zeros((4, 3)), np.zeros((1, 2)), r"\(N, 2\)")])
def test_spacing_of_too_few_points_is_refused_by_name(points, queries, message):
    with pytest.raises(ValueError, match=message):
        neighbour_spacing(points, queries)
