"""Scripted demonstrators of the paper, one per env: `expert = make_expert(env); expert.reset();
action = expert.act(obs)`.

Experts read privileged state from `env.unwrapped` and draw all their noise from `env.unwrapped.np_random`,
so a seeded reset gives the same demonstration every time. Each ends its episode at rest on the goal.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from sim_envs.button2d import Button2DEnv
from sim_envs.button_panel import ButtonPanelEnv
from sim_envs.peg_insertion import PegInsertionEnv


def _capped(velocity: np.ndarray, max_norm: float) -> np.ndarray:
    norm = float(np.linalg.norm(velocity))
    return velocity if norm <= max_norm else velocity * (max_norm / norm)


class Expert:
    def __init__(self, env: gym.Env):
        self.env = env
        self.u = env.unwrapped

    @property
    def rng(self) -> np.random.Generator:
        return self.u.np_random

    def reset(self) -> None:
        """Call after env.reset(): draws this episode's noise (aim points, waypoints)."""

    def act(self, obs: dict | None = None) -> np.ndarray:
        raise NotImplementedError


class Button2DExpert(Expert):
    """Moves in one of eight directions towards the goal each step (paper IV-A.1), slowing to stop on it."""

    aim_jitter = 0.01  # m, uniform per axis: where on the square the expert stops
    stop_radius = 0.004  # m: close enough -> command zero velocity and come to rest

    def reset(self) -> None:
        self.aim = self.u.goal_point(self.u.goal)[:2] + self.rng.uniform(-self.aim_jitter, self.aim_jitter, 2)

    def act(self, obs: dict | None = None) -> np.ndarray:
        error = self.aim - self.u.ee_pos
        dist = float(np.linalg.norm(error))
        if dist < self.stop_radius:
            return np.zeros(2, np.float32)
        angle = round(math.atan2(error[1], error[0]) / (math.pi / 4)) * (math.pi / 4)
        direction = np.array([math.cos(angle), math.sin(angle)])
        # Distance along the chosen direction that brings the disc closest to the aim point this step.
        along = float(error @ direction)
        speed = min(self.u.max_speed, max(along, 0.0) / self.u.control_dt)
        return (speed * direction).astype(np.float32)


class _WaypointExpert(Expert):
    """Straight line to a waypoint (P-controlled, speed-capped), then a slow straight-down approach that
    decelerates towards the final point but keeps creeping down at `creep_speed` until the env reports
    success, so the episode ends almost at rest yet always completes against contact forces."""

    gain = 0.5  # fraction of the remaining error closed per control step
    switch_radius = 0.0015  # m: waypoint reached
    final_speed = 0.06  # m/s cap for the downward phase
    creep_speed = 0.01  # m/s minimum downward speed command in the downward phase
    line_noise = 0.0  # std of the velocity noise on the line, as a fraction of max_speed

    def _plan(self) -> tuple[np.ndarray, np.ndarray]:
        """(waypoint above the goal, final point); draws the episode's noise."""
        raise NotImplementedError

    def reset(self) -> None:
        self.waypoint, self.final = self._plan()
        self.phase = 0

    def act(self, obs: dict | None = None) -> np.ndarray:
        pos = self.u.ee_pos.astype(np.float64)
        vmax, dt = self.u.max_speed, self.u.control_dt
        if self.phase == 0:
            error = self.waypoint - pos
            dist = float(np.linalg.norm(error))
            if dist > self.switch_radius:
                velocity = _capped(error * self.gain / dt, vmax)
                if self.line_noise:  # noise on the line that fades out near the waypoint
                    fade = min(1.0, dist / 0.05)
                    velocity = velocity + self.rng.normal(0.0, self.line_noise * vmax * fade, 3)
                return _capped(velocity, vmax).astype(np.float32)
            self.phase = 1
        velocity = (self.final - pos) * self.gain / dt
        velocity[2] = min(velocity[2], -self.creep_speed)
        return _capped(velocity, self.final_speed).astype(np.float32)


class ButtonPanelExpert(_WaypointExpert):
    """Noisy straight line from the random start to above the button, then down to press (paper IV-A.2).

    The press point has Gaussian noise (std `press_sigma`, clipped so the tip still lands on the cap).
    """

    press_sigma = 0.003
    press_clip = 0.006
    hover_height = 0.02  # m above the cap top
    press_depth = 0.007  # m below the cap's rest height (threshold 6 mm): where the deceleration aims
    creep_speed = 0.012  # m/s: the velocity servo then pushes with ~5 N, twice the spring force at 6 mm
    line_noise = 0.1

    def _plan(self) -> tuple[np.ndarray, np.ndarray]:
        top = self.u.goal_point(self.u.goal)
        xy = top[:2] + np.clip(self.rng.normal(0.0, self.press_sigma, 2), -self.press_clip, self.press_clip)
        tip_on_cap = top[2] + self.u.tip_radius
        return np.array([*xy, tip_on_cap + self.hover_height]), np.array([*xy, tip_on_cap - self.press_depth])


class PegInsertionExpert(_WaypointExpert):
    """Straight line from the random start to a waypoint of random height above the hole, then straight
    down into it (paper IV-A.3); no noise on the final position (the clearance is only 3 mm)."""

    waypoint_height = (0.02, 0.06)  # m above the board's top face
    final_depth = 0.022  # m below the top face: 2 mm past the success depth, 8 mm above the hole's bottom

    def _plan(self) -> tuple[np.ndarray, np.ndarray]:
        hole = self.u.goal_point(self.u.goal)
        height = self.rng.uniform(*self.waypoint_height)
        return hole + np.array([0.0, 0.0, height]), hole - np.array([0.0, 0.0, self.final_depth])


def make_expert(env: gym.Env) -> Expert:
    """The scripted demonstrator matching `env` (a gym.make'd env or its unwrapped instance)."""
    u = env.unwrapped
    if isinstance(u, Button2DEnv):
        return Button2DExpert(env)
    if isinstance(u, ButtonPanelEnv):
        return ButtonPanelExpert(env)
    if isinstance(u, PegInsertionEnv):
        return PegInsertionExpert(env)
    raise TypeError(f"no scripted expert for {type(u).__name__}")
