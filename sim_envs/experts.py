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


def make_expert(env: gym.Env) -> Expert:
    """The scripted demonstrator matching `env` (a gym.make'd env or its unwrapped instance)."""
    u = env.unwrapped
    if isinstance(u, Button2DEnv):
        return Button2DExpert(env)
    raise TypeError(f"no scripted expert for {type(u).__name__}")
