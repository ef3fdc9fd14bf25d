"""Goals of the 3x3 (or 4x4) target grids: parsing, names and the named subsets used in the paper."""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

Goal = tuple[int, int]

GRID_3X3: list[Goal] = [(r, c) for r in range(3) for c in range(3)]

# Named training subsets; all are defined on the 3x3 grid (row 0 = top, column 0 = left).
GOAL_SETS: dict[str, list[Goal]] = {
    "all": GRID_3X3,
    "corners": [(0, 0), (0, 2), (2, 0), (2, 2)],
    "center": [(1, 1)],
    "diagonal": [(0, 0), (1, 1), (2, 2)],
    "anti_diagonal": [(0, 2), (1, 1), (2, 0)],
    "corners_center": [(0, 0), (0, 2), (1, 1), (2, 0), (2, 2)],
    "cross": [(0, 1), (1, 0), (1, 1), (1, 2), (2, 1)],
    "edges": [(0, 1), (1, 0), (1, 2), (2, 1)],
    "top_row": [(0, 0), (0, 1), (0, 2)],
    "left_column": [(0, 0), (1, 0), (2, 0)],
    "peg_paper": [(1, 1), (1, 2), (2, 1)],  # the paper's example three-hole subset (Fig. 6)
}

_GOAL_RE = re.compile(r"^\s*r(\d+)\s*c(\d+)\s*$|^\s*\(?\s*(\d+)\s*[,\s]\s*(\d+)\s*\)?\s*$", re.IGNORECASE)


def _valid_list(valid: Sequence[Goal]) -> str:
    return ", ".join(goal_name(g) for g in valid)


def _coerce(x: object) -> Goal | None:
    if isinstance(x, str):
        m = _GOAL_RE.match(x)
        if m:
            a, b = (m.group(1), m.group(2)) if m.group(1) is not None else (m.group(3), m.group(4))
            return int(a), int(b)
    elif isinstance(x, Iterable):
        items = list(x)
        try:
            if len(items) == 2 and all(float(v) == int(v) for v in items):
                return int(items[0]), int(items[1])
        except (TypeError, ValueError):
            return None
    return None


def parse_goal(x: object, valid: Sequence[Goal] | None = None) -> Goal:
    """(r, c), [r, c], "r1c2" or "1,2" -> a (row, col) tuple, checked against `valid` (default: 3x3)."""
    valid = GRID_3X3 if valid is None else [tuple(g) for g in valid]
    goal = _coerce(x)
    if goal is None or goal not in valid:
        raise ValueError(f"unknown goal {x!r}; valid goals are: {_valid_list(valid)}")
    return goal


def goal_name(goal: object) -> str:
    """Canonical short name, e.g. (1, 2) -> "r1c2" (used as dataset task keys and in file names)."""
    g = _coerce(goal)
    if g is None:
        raise ValueError(f"not a goal: {goal!r}; expected (row, col), 'r1c2' or '1,2'")
    return f"r{g[0]}c{g[1]}"


def resolve_goals(spec: object, valid: Sequence[Goal] | None = None) -> list[Goal]:
    """A set name ("corners"), a comma string ("r0c0,r2c2" or "0,0;2,2") or a list of goals -> goal list.

    `valid` defaults to the 3x3 grid; the set name "all" resolves to `valid`.
    """
    valid_list = GRID_3X3 if valid is None else [tuple(g) for g in valid]
    if isinstance(spec, str):
        key = spec.strip()
        if key == "all":
            return list(valid_list)
        if key in GOAL_SETS:
            return [parse_goal(g, valid_list) for g in GOAL_SETS[key]]
        if _GOAL_RE.match(key):
            return [parse_goal(key, valid_list)]
        parts = re.findall(r"r\d+\s*c\d+|\d+\s*,\s*\d+", key, flags=re.IGNORECASE)
        if not parts:
            raise ValueError(
                f"unknown goal set {spec!r}; use one of {sorted(GOAL_SETS)} or goals from: "
                f"{_valid_list(valid_list)}"
            )
        goals = [parse_goal(p, valid_list) for p in parts]
    else:
        items = list(spec)  # type: ignore[arg-type]
        if len(items) == 2 and all(isinstance(v, int) for v in items):
            items = [items]  # a single (r, c)
        goals = [parse_goal(g, valid_list) for g in items]
    if not goals:
        raise ValueError(f"empty goal list; valid goals are: {_valid_list(valid_list)}")
    return list(dict.fromkeys(goals))  # de-duplicate, keep order
