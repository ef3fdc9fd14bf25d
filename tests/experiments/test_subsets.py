"""Training-goal subsets: seeded random draws and the informative (space-spanning) choice."""

from __future__ import annotations

import math

import pytest

from experiments.subsets import (
    convex_hull,
    grid_goals,
    hull_area,
    in_hull,
    informative_subset,
    random_subsets,
)
from sim_envs.goals import GRID_3X3


@pytest.mark.parametrize("k", range(1, 10))
def test_random_subsets_have_size_k_are_distinct_and_sorted(k):
    subsets = random_subsets(GRID_3X3, k, 3, seed=0)
    assert len(subsets) == min(3, math.comb(9, k))
    assert all(len(s) == k and len(set(s)) == k and s == sorted(s) for s in subsets)
    assert len({tuple(s) for s in subsets}) == len(subsets)
    assert all(set(s) <= set(GRID_3X3) for s in subsets)


def test_random_subsets_are_reproducible_and_depend_on_the_seed():
    assert random_subsets(GRID_3X3, 3, 3, seed=7) == random_subsets(GRID_3X3, 3, 3, seed=7)
    draws = {tuple(map(tuple, random_subsets(GRID_3X3, 3, 3, seed=s))) for s in range(5)}
    assert len(draws) > 1
    # the goal order does not matter
    assert random_subsets(list(reversed(GRID_3X3)), 4, 2, seed=1) == random_subsets(GRID_3X3, 4, 2, seed=1)


def test_random_subsets_k9_is_the_whole_grid_and_small_pools_are_exhausted():
    assert random_subsets(GRID_3X3, 9, 3, seed=0) == [sorted(GRID_3X3)]
    assert len(random_subsets(GRID_3X3, 8, 20, seed=0)) == 9


@pytest.mark.parametrize("bad", [0, 10])
def test_subset_sizes_outside_the_grid_are_refused(bad):
    with pytest.raises(ValueError, match="k="):
        random_subsets(GRID_3X3, bad, 1, seed=0)
    with pytest.raises(ValueError, match="k="):
        informative_subset(bad)


def test_informative_k3_is_an_l_of_corners_spanning_both_axes():
    subset = informative_subset(3)
    assert subset == [(0, 0), (0, 2), (2, 0)]
    rows, cols = {r for r, _ in subset}, {c for _, c in subset}
    assert rows == {0, 2} and cols == {0, 2}  # both tau axes vary over their full range


def test_informative_subsets_are_deterministic_and_grow_sensibly():
    chosen = {k: informative_subset(k) for k in range(1, 10)}
    assert chosen == {k: informative_subset(k) for k in range(1, 10)}
    assert all(len(s) == k and s == sorted(s) for k, s in chosen.items())
    assert chosen[1] == [(1, 1)]  # the centre is nearest to every goal
    assert chosen[4] == [(0, 0), (0, 2), (2, 0), (2, 2)]
    assert chosen[5] == [(0, 0), (0, 2), (1, 1), (2, 0), (2, 2)]
    assert chosen[9] == sorted(GRID_3X3)
    for k in range(4, 10):  # from 4 goals on, every goal lies inside the training goals' hull
        hull = convex_hull(chosen[k])
        assert all(in_hull(g, hull) for g in GRID_3X3)


def test_convex_hull_helpers():
    assert convex_hull([(1, 1)]) == [(1, 1)]
    assert convex_hull([(0, 0), (1, 1), (2, 2)]) == [(0, 0), (2, 2)]  # collinear: the end points
    square = convex_hull(grid_goals(3, 3))
    assert sorted(square) == [(0, 0), (0, 2), (2, 0), (2, 2)] and hull_area(square) == 4.0
    assert in_hull((1, 1), [(0, 0), (2, 2)]) and not in_hull((1, 0), [(0, 0), (2, 2)])
    triangle = convex_hull([(0, 0), (0, 2), (2, 0)])
    assert hull_area(triangle) == 2.0
    assert in_hull((1, 1), triangle) and not in_hull((2, 2), triangle)
    assert len(grid_goals(4, 4)) == 16
