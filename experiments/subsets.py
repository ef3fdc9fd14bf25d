"""Training-goal subsets of a goal grid: seeded random draws and an informative (space-spanning) choice.

Goals are (row, col) tuples as in `sim_envs.goals`; every subset is returned sorted.

The informative subset of size k is found by exhaustive search over all C(n, k) subsets (126 at most on
the 3x3 grid), maximising, in this order:

1. how many grid goals lie inside or on the convex hull of the subset (unseen goals are then reached by
   interpolating tau, not by extrapolating it),
2. the hull's area,
3. how many distinct rows plus distinct columns the subset holds (both tau axes vary),
4. coverage: minus the summed distance of every grid goal to its nearest training goal,

and breaking the remaining ties by the lexicographically smallest subset, so the choice is deterministic.
On the 3x3 grid this gives the centre for k=1, an L of three corners ((0,0), (0,2), (2,0)) for k=3, the four
corners for k=4 and the corners plus the centre for k=5.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from sim_envs.goals import GRID_3X3, Goal


def grid_goals(rows: int = 3, cols: int = 3) -> list[Goal]:
    """All (row, col) goals of a rows x cols grid, row-major."""
    return [(r, c) for r in range(rows) for c in range(cols)]


def random_subsets(goals: Sequence[Goal], k: int, n: int, seed: int) -> list[list[Goal]]:
    """``n`` distinct random subsets of size ``k`` (all of them if there are fewer), reproducible.

    The draw depends only on (seed, k) and the goal list, so every tau variant of a sweep trains on the same
    subsets.
    """
    goals = sorted(tuple(g) for g in goals)
    if not 1 <= k <= len(goals):
        raise ValueError(f"k={k}: a subset size must be between 1 and {len(goals)}")
    if n < 1:
        raise ValueError(f"n={n}: ask for at least one subset")
    combos = list(itertools.combinations(goals, k))
    rng = np.random.default_rng([seed, k])
    picks = rng.choice(len(combos), size=min(n, len(combos)), replace=False)
    return [list(combos[int(i)]) for i in picks]


def informative_subset(k: int, goals: Sequence[Goal] = GRID_3X3) -> list[Goal]:
    """The k training goals that best span the goal space (see the module docstring for the criteria)."""
    goals = sorted(tuple(g) for g in goals)
    if not 1 <= k <= len(goals):
        raise ValueError(f"k={k}: a subset size must be between 1 and {len(goals)}")
    best = max(itertools.combinations(goals, k), key=lambda subset: _score(subset, goals))
    return list(best)


def _score(subset: tuple[Goal, ...], goals: list[Goal]) -> tuple:
    hull = convex_hull(subset)
    covered = sum(in_hull(g, hull) for g in goals)
    spread = len({r for r, _ in subset}) + len({c for _, c in subset})
    coverage = -sum(min(math.dist(g, s) for s in subset) for g in goals)
    # max() keeps the first maximum: negate the subset so that the lexicographically smallest one wins.
    return covered, hull_area(hull), spread, round(coverage, 9), tuple((-r, -c) for r, c in subset)


def _cross(o: Goal, a: Goal, b: Goal) -> int:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points: Sequence[Goal]) -> list[Goal]:
    """Vertices of the convex hull, counter-clockwise, collinear points dropped (Andrew's monotone chain).

    One point gives [p]; collinear points give the two end points.
    """
    pts = sorted(set(tuple(p) for p in points))
    if len(pts) <= 2:
        return pts
    lower: list[Goal] = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[Goal] = []
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def in_hull(point: Goal, hull: Sequence[Goal]) -> bool:
    """Whether ``point`` lies inside or on the boundary of a hull from `convex_hull` (exact integer test)."""
    point = tuple(point)
    if len(hull) == 1:
        return point == tuple(hull[0])
    if len(hull) == 2:
        a, b = hull
        return (
            _cross(a, b, point) == 0
            and min(a[0], b[0]) <= point[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= point[1] <= max(a[1], b[1])
        )
    return all(_cross(hull[i], hull[(i + 1) % len(hull)], point) >= 0 for i in range(len(hull)))


def hull_area(hull: Sequence[Goal]) -> float:
    """Area of a hull polygon (0 for a point or a segment), by the shoelace formula."""
    if len(hull) < 3:
        return 0.0
    twice = sum(_cross((0, 0), hull[i], hull[(i + 1) % len(hull)]) for i in range(len(hull)))
    return abs(twice) / 2.0
