"""Target arrangements of the paper's Fig. 7/8, in units of the grid pitch around the grid centre.

Positions are (x right, y up) for the physical targets in row-major (row, col) order; row 0 is the top
row. They are chosen so targets whose footprint is at most 0.45 pitch never overlap. `shift` is the regular
grid; the env adds a random translation of the whole grid each episode.
"""

from __future__ import annotations

import numpy as np

LAYOUTS = ("grid", "shift", "column", "scramble", "clump")
_FIXED_SEED = 20190415  # constant so `scramble` is the same arrangement in every run and process


def layout_positions(layout: str, rows: int, cols: int) -> np.ndarray:
    """(rows*cols, 2) target centres in pitch units for a fixed (non-random) arrangement."""
    r, c = np.divmod(np.arange(rows * cols), cols)
    grid = np.stack([c - (cols - 1) / 2, (rows - 1) / 2 - r], axis=1).astype(np.float64)
    n = rows * cols
    if layout in ("grid", "shift"):
        return grid
    if layout == "column":
        # A tall staggered column: two interleaved sub-columns, targets evenly spaced top to bottom.
        half_h = 0.6 * (rows - 1) if rows > 3 else 1.2
        y = np.linspace(half_h, -half_h, n)
        x = np.where(np.arange(n) % 2 == 0, -0.35, 0.35)
        return np.stack([x, y], axis=1)
    if layout == "scramble":
        # The grid's positions handed out in a fixed shuffled order, with a fixed small jitter.
        rng = np.random.default_rng(_FIXED_SEED)
        perm = rng.permutation(n)
        jitter = rng.uniform(-0.15, 0.15, size=(n, 2))
        return grid[perm] + jitter
    if layout == "clump":
        # Bunched together and off-centre (towards the bottom right).
        return 0.55 * grid + np.array([0.45, -0.35])
    raise ValueError(f"unknown layout {layout!r}; valid layouts are: {', '.join(LAYOUTS)}")
