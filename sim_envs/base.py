"""Shared base of the ParamSkill MuJoCo environments (paper section IV).

The end-effector is a dynamic body on slide joints (x, y[, z]) driven by velocity actuators and compensated
for gravity. It stands in for a robot arm's end-effector (its tool centre point) under Cartesian velocity
control -- the paper's control output is the EE linear velocity. It is not a mocap body, so contacts push
back on it: the peg is stopped by the board walls and a button only moves when the tip presses it.

Everything seen in the image is a geom in the physics. The goal grid is a set of target bodies under one
root body; layouts move the targets (fixed arrangements at construction, `shift` moves the root at reset).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from sim_envs.goals import Goal, goal_name, parse_goal, resolve_goals
from sim_envs.layouts import LAYOUTS, layout_positions
from sim_envs.rendering import RGBDRenderer

ASSETS = Path(__file__).parent / "assets"
GOAL_REPRS = ("index", "pixel", "onehot")
VISUAL_GROUPS = {"buttons": 1, "ducks": 2}  # geom group of each visual variant in the MJCF files
HISTORY = 5  # EE positions in `agent_pos`, newest first (paper: P_{t-5:t-1})
ONEHOT_SEED = 1789  # constant: the goal -> one-hot slot permutation is identical in every run and process


class ParamSkillEnv(gym.Env):
    """Goal-parameterised MuJoCo task: observation dict (RGB, depth, EE history, tau), EE-velocity action.

    Subclasses set the class attributes below and implement `_sample_start`, `_is_success` and
    `task_description`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    xml_name: str
    ee_axes: tuple[str, ...] = ("x", "y", "z")
    grid_shape: tuple[int, int] = (3, 3)  # physical targets (rows, cols); row 0 is the top of the image
    pitch: float  # distance between neighbouring targets (m)
    max_speed: float  # action bound (m/s)
    shift_range: tuple[float, float]  # half-range of the random grid translation for layout="shift" (m)
    supported_layouts: tuple[str, ...] = LAYOUTS
    supported_visuals: tuple[str, ...] = ("buttons", "ducks")
    control_dt: float = 0.1  # one env step = 0.1 s of simulation (10 Hz control)

    def __init__(
        self,
        goal_repr: str = "index",
        layout: str = "grid",
        visual: str = "buttons",
        goals: list | str | None = None,
        image_width: int = 160,
        image_height: int = 120,
        render_mode: str | None = "rgb_array",
        render_images: bool = True,
    ):
        """`render_images=False` skips rendering (zero images): physics-only benchmarks and fast rollouts."""
        name = type(self).__name__
        if goal_repr not in GOAL_REPRS:
            raise ValueError(f"{name}: goal_repr={goal_repr!r}; valid values are: {', '.join(GOAL_REPRS)}")
        if layout not in self.supported_layouts:
            valid = ", ".join(self.supported_layouts)
            raise ValueError(f"{name}: layout={layout!r} is not supported; valid layouts are: {valid}")
        if visual not in self.supported_visuals:
            valid = ", ".join(self.supported_visuals)
            raise ValueError(f"{name}: visual={visual!r} is not supported; valid visuals are: {valid}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"{name}: render_mode={render_mode!r}; only 'rgb_array' (or None) is supported")
        self.goal_repr, self.layout, self.visual = goal_repr, layout, visual
        self.render_mode = render_mode
        self.render_images = render_images
        self.width, self.height = int(image_width), int(image_height)

        self.model = mujoco.MjModel.from_xml_path(str(ASSETS / self.xml_name))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._n_substeps = max(1, round(self.control_dt / m.opt.timestep))
        self._dim = len(self.ee_axes)
        self._ee_site = m.site("ee").id
        self._ee_qpos = np.array([m.jnt_qposadr[m.joint(f"ee_{a}").id] for a in self.ee_axes])
        self._ee_qvel = np.array([m.jnt_dofadr[m.joint(f"ee_{a}").id] for a in self.ee_axes])
        self._ee_act = np.array([m.actuator(f"v_{a}").id for a in self.ee_axes])
        self._camera = m.camera("top").id
        self._root = m.body("targets").id
        self._root_pos0 = m.body_pos[self._root].copy()
        rows, cols = self.grid_shape
        self.physical_goals: list[Goal] = [(r, c) for r in range(rows) for c in range(cols)]
        self._goal_site = {g: m.site(f"goal_{g[0]}{g[1]}").id for g in self.physical_goals}
        if layout not in ("grid", "shift"):
            for g, xy in zip(self.physical_goals, layout_positions(layout, rows, cols), strict=True):
                m.body_pos[m.body(f"target_{g[0]}{g[1]}").id, :2] = self.pitch * xy
        self._vopt = mujoco.MjvOption()
        self._vopt.sitegroup[:] = 0  # sites are invisible markers (goal centres, EE point)
        for variant, group in VISUAL_GROUPS.items():
            if variant != visual:  # the other variant leaves the scene: hidden and non-colliding
                self._vopt.geomgroup[group] = 0
                m.geom_contype[m.geom_group == group] = 0
                m.geom_conaffinity[m.geom_group == group] = 0

        self.all_goals: list[Goal] = self._all_goals()
        self.goals: list[Goal] = self.all_goals if goals is None else resolve_goals(goals, self.all_goals)
        n = len(self.all_goals)
        slots = np.random.default_rng(ONEHOT_SEED).permutation(n)
        self._onehot_slot = {g: int(slot) for g, slot in zip(self.all_goals, slots, strict=True)}
        if goal_repr == "index":
            max_r = max(g[0] for g in self.all_goals)
            max_c = max(g[1] for g in self.all_goals)
            self.goal_space_low = np.zeros(2, np.float32)
            self.goal_space_high = np.array([max_r, max_c], np.float32)
            self.goal_param_names = ["row", "col"]
        elif goal_repr == "pixel":
            self.goal_space_low = np.zeros(2, np.float32)
            self.goal_space_high = np.array([self.width - 1, self.height - 1], np.float32)
            self.goal_param_names = ["u_px", "v_px"]
        else:
            self.goal_space_low = np.zeros(n, np.float32)
            self.goal_space_high = np.ones(n, np.float32)
            self.goal_param_names = [f"onehot_{i}" for i in range(n)]

        h, w = self.height, self.width
        self.observation_space = spaces.Dict(
            {
                "pixels": spaces.Dict({"rgb": spaces.Box(0, 255, (h, w, 3), np.uint8)}),
                "depth": spaces.Box(0.0, np.inf, (h, w, 1), np.float32),  # metres
                "agent_pos": spaces.Box(-10.0, 10.0, (HISTORY * self._dim,), np.float32),  # metres
                "goal_param": spaces.Box(self.goal_space_low, self.goal_space_high, dtype=np.float32),
            }
        )
        self.action_space = spaces.Box(-self.max_speed, self.max_speed, (self._dim,), np.float32)

        self._renderer: RGBDRenderer | None = None
        self._frame: np.ndarray | None = None
        self._blank = (np.zeros((h, w, 3), np.uint8), np.zeros((h, w, 1), np.float32))
        mujoco.mj_forward(m, self.data)
        self.goal: Goal = self.goals[0]
        self._goal_points = self._compute_goal_points()
        self._history = np.tile(self.ee_pos, HISTORY)

    # ----------------------------------------------------------------- subclass hooks
    def _all_goals(self) -> list[Goal]:
        return list(self.physical_goals)

    def _sample_start(self) -> np.ndarray:
        """Initial EE joint positions (world coordinates of the EE point), drawn from self.np_random."""
        raise NotImplementedError

    def _is_success(self) -> bool:
        raise NotImplementedError

    def _describe(self, row: int, col: int) -> str:
        """Plain-English task of the goal at (row, col); one distinct string per goal."""
        raise NotImplementedError

    @property
    def task(self) -> str:
        """The current goal's short name ("r0c2"); vector-env wrappers query it (a missing attribute
        shuts down an async worker)."""
        return goal_name(self.goal)

    def task_description(self, goal: object | None = None) -> str:
        """The task of `goal`, or of the current episode's goal (vector envs call it with no argument)."""
        return self._describe(*parse_goal(self.goal if goal is None else goal, self.all_goals))

    # ----------------------------------------------------------------- goal parameter tau
    @property
    def ee_pos(self) -> np.ndarray:
        """EE point (tool centre) in world metres, (x, y) for the planar env, (x, y, z) otherwise."""
        return self.data.site_xpos[self._ee_site, : self._dim].astype(np.float32)

    def _compute_goal_points(self) -> dict[Goal, np.ndarray]:
        return {g: self.data.site_xpos[self._goal_site[g]].copy() for g in self.physical_goals}

    def goal_point(self, goal: object) -> np.ndarray:
        """World position (m) of a goal's centre in the current episode's scene."""
        return self._goal_points[parse_goal(goal, self.all_goals)].copy()

    def project(self, point: np.ndarray) -> np.ndarray:
        """World point -> (u, v) image coordinates in pixels: u = column from the left, v = row from the top,
        with pixel centres at integers (the top-left pixel's centre is (0, 0))."""
        cam_pos = self.data.cam_xpos[self._camera]
        cam_mat = self.data.cam_xmat[self._camera].reshape(3, 3)
        x, y, z = cam_mat.T @ (np.asarray(point, np.float64) - cam_pos)  # camera looks along its -z axis
        f = 0.5 * self.height / math.tan(math.radians(self.model.cam_fovy[self._camera]) / 2)
        return np.array([(self.width - 1) / 2 + f * x / -z, (self.height - 1) / 2 - f * y / -z])

    def goal_param_of(self, goal: object) -> np.ndarray:
        """tau of a goal under this env's goal_repr and the current episode's layout (float32)."""
        g = parse_goal(goal, self.all_goals)
        if self.goal_repr == "index":
            return np.array(g, np.float32)
        if self.goal_repr == "pixel":
            return self.project(self._goal_points[g]).astype(np.float32)
        onehot = np.zeros(len(self.all_goals), np.float32)
        onehot[self._onehot_slot[g]] = 1.0
        return onehot

    # ----------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        options = options or {}
        if options.get("goal") is not None:
            self.goal = parse_goal(options["goal"], self.all_goals)
        else:
            self.goal = self.goals[int(self.np_random.integers(len(self.goals)))]
        if self.layout == "shift":
            offset = self.np_random.uniform(-1.0, 1.0, 2) * np.asarray(self.shift_range)
            m.body_pos[self._root, :2] = self._root_pos0[:2] + offset
        mujoco.mj_kinematics(m, d)  # goal sites at their new place before the start is drawn
        d.qpos[self._ee_qpos] = self._sample_start()
        mujoco.mj_forward(m, d)
        self._goal_points = self._compute_goal_points()
        self._goal_param = self.goal_param_of(self.goal)
        self._history = np.tile(self.ee_pos, HISTORY)
        return self._observation(), self._info(self._is_success())

    def step(self, action):
        a = np.nan_to_num(np.asarray(action, np.float64).reshape(self._dim), nan=0.0)
        self.data.ctrl[self._ee_act] = np.clip(a, -self.max_speed, self.max_speed)
        mujoco.mj_step(self.model, self.data, nstep=self._n_substeps)
        self._history = np.concatenate([self.ee_pos, self._history[: -self._dim]])
        success = self._is_success()
        return self._observation(), float(success), success, False, self._info(success)

    def _info(self, success: bool) -> dict[str, Any]:
        return {"is_success": bool(success), "goal": self.goal, "goal_name": goal_name(self.goal)}

    def _observation(self) -> dict[str, Any]:
        if self.render_images:
            rgb, depth = self._render_rgbd()
        else:
            rgb, depth = np.zeros_like(self._blank[0]), np.zeros_like(self._blank[1])
            self._frame = None
        return {
            "pixels": {"rgb": rgb},
            "depth": depth,
            "agent_pos": self._history.astype(np.float32),
            "goal_param": self._goal_param.copy(),
        }

    def _render_rgbd(self) -> tuple[np.ndarray, np.ndarray]:
        if self._renderer is None:  # lazily, so each forked / forkserver worker owns its GL context
            self._renderer = RGBDRenderer(self.model, self._camera, self.width, self.height, self._vopt)
        rgb, depth = self._renderer.render(self.data)
        self._frame = rgb
        return rgb, depth

    def render(self) -> np.ndarray | None:
        """The RGB frame of the current state (the observation's frame when one was rendered)."""
        if self.render_mode is None:
            return None
        if self._frame is None:
            self._render_rgbd()
        return self._frame.copy()

    def segment(self) -> tuple[np.ndarray, np.ndarray]:
        """(geom id per pixel or -1, depth) of the current state; a test/debug aid."""
        if self._renderer is None:
            self._renderer = RGBDRenderer(self.model, self._camera, self.width, self.height, self._vopt)
        return self._renderer.segment(self.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
