"""2D button grid (paper IV-A.1): stop the black disc on the chosen blue square of a 3x3 grid."""

from __future__ import annotations

import numpy as np

from sim_envs.base import ParamSkillEnv


class Button2DEnv(ParamSkillEnv):
    """Planar disc under velocity control over a 0.8 m x 0.6 m scene, seen from a top-down camera.

    Success: the disc has come to a complete stop (speed < `stop_speed`) with its centre on the target
    square (within the square's half-width).
    """

    xml_name = "button2d.xml"
    ee_axes = ("x", "y")
    pitch = 0.15
    max_speed = 0.25
    shift_range = (0.12, 0.06)
    square_half = 0.03
    stop_speed = 0.01  # m/s: 1 mm per control step
    start_inset = (0.365, 0.265)  # x of the right edge, y of the top edge where episodes start

    def _sample_start(self) -> np.ndarray:
        # Uniform over the union of the top and right edges (by length).
        ex, ey = self.start_inset
        s = self.np_random.uniform(0.0, 2 * ex + 2 * ey)
        if s < 2 * ex:
            return np.array([s - ex, ey])
        return np.array([ex, s - 2 * ex - ey])

    def _is_success(self) -> bool:
        offset = self.ee_pos - self._goal_points[self.goal][:2]
        speed = np.linalg.norm(self.data.qvel[self._ee_qvel])
        return bool(np.max(np.abs(offset)) <= self.square_half and speed < self.stop_speed)

    def _describe(self, row: int, col: int) -> str:
        thing = "square" if self.visual == "buttons" else "duck"
        return f"stop on the {thing} at row {row}, column {col}"
