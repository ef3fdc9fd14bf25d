"""3D button panel (paper IV-A.2): press the chosen spring-loaded button of a 4x4 panel with the EE tip."""

from __future__ import annotations

import numpy as np

from sim_envs.base import ParamSkillEnv
from sim_envs.goals import Goal


class ButtonPanelEnv(ParamSkillEnv):
    """4x4 physical buttons; goals are the top-left 3x3 section (row/col 0..2) unless `full_panel=True`.

    Success: the target button is pressed past `press_threshold` and no other button is.
    """

    xml_name = "button_panel.xml"
    grid_shape = (4, 4)
    pitch = 0.06
    max_speed = 0.15
    shift_range = (0.04, 0.04)
    press_threshold = 0.006  # m of the 10 mm travel
    tip_radius = 0.007
    start_xy_range = 0.1  # m around the panel centre
    start_height = (0.10, 0.18)  # m, tip height above the table

    def __init__(self, *, full_panel: bool = False, **kwargs):
        """`full_panel=True` makes all 16 buttons goals (index tau 0..3, one-hot 16-d)."""
        self.full_panel = full_panel
        super().__init__(**kwargs)
        m = self.model
        self._button_qpos = np.array(
            [m.jnt_qposadr[m.joint(f"button_{r}{c}").id] for r, c in self.physical_goals]
        )

    def _all_goals(self) -> list[Goal]:
        n = 4 if self.full_panel else 3
        return [(r, c) for r in range(n) for c in range(n)]

    def _sample_start(self) -> np.ndarray:
        centre = self.data.xpos[self._root]
        xy = centre[:2] + self.np_random.uniform(-self.start_xy_range, self.start_xy_range, 2)
        return np.array([xy[0], xy[1], self.np_random.uniform(*self.start_height)])

    @property
    def button_depths(self) -> np.ndarray:
        """How far each physical button is pushed in (m), row-major over the 4x4 panel."""
        return -self.data.qpos[self._button_qpos]

    def _is_success(self) -> bool:
        pressed = self.button_depths > self.press_threshold
        target = self.physical_goals.index(self.goal)
        return bool(pressed[target] and pressed.sum() == 1)

    def _describe(self, row: int, col: int) -> str:
        thing = "button" if self.visual == "buttons" else "duck"
        return f"press the {thing} at row {row}, column {col}"
