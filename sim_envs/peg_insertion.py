"""Peg insertion (paper IV-A.3): insert the held peg into the chosen hole of a 3x3 board."""

from __future__ import annotations

import numpy as np

from sim_envs.base import ParamSkillEnv


class PegInsertionEnv(ParamSkillEnv):
    """Round peg (10 mm radius capsule) and square holes (13 mm half-width): 3 mm clearance per side.

    Success: the peg tip is at least `insert_depth` below the board's top face inside the target hole.
    Only the `grid` and `shift` layouts exist (the holes are cut into one board) and only the plain visual.
    """

    xml_name = "peg_insertion.xml"
    pitch = 0.06
    max_speed = 0.15
    shift_range = (0.04, 0.04)
    supported_layouts = ("grid", "shift")
    supported_visuals = ("buttons",)
    board_top = 0.03  # m, top face of the board (its thickness; it rests on the table)
    board_half = 0.12  # m, half the board's side
    hole_half = 0.013
    peg_radius = 0.01
    insert_depth = 0.02
    start_xy_range = 0.08  # m around the board centre
    start_height = (0.08, 0.15)  # m, tip height above the table

    def _sample_start(self) -> np.ndarray:
        centre = self.data.xpos[self._root]
        xy = centre[:2] + self.np_random.uniform(-self.start_xy_range, self.start_xy_range, 2)
        return np.array([xy[0], xy[1], self.np_random.uniform(*self.start_height)])

    def _is_success(self) -> bool:
        tip = self.ee_pos
        hole = self._goal_points[self.goal]
        inside = np.max(np.abs(tip[:2] - hole[:2])) <= self.hole_half
        return bool(inside and tip[2] <= hole[2] - self.insert_depth)

    def _describe(self, row: int, col: int) -> str:
        return f"insert the peg into the hole at row {row}, column {col}"
