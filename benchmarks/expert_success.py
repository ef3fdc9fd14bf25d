"""Scripted-expert success over 100 seeded episodes per env (all goals), judged by the env's is_success.

    MUJOCO_GL=egl python benchmarks/expert_success.py [--episodes 100] [--layout grid]

Seeds 0..N-1; goals cycle through all goals so every goal gets the same number of episodes.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import sim_envs  # noqa: E402
from sim_envs.experts import make_expert  # noqa: E402


def run(env_id: str, episodes: int, **kwargs) -> tuple[float, list[int], dict]:
    env = gym.make(env_id, render_images=False, **kwargs)
    expert = make_expert(env)
    goals = env.unwrapped.all_goals
    successes, lengths, failures = [], [], {}
    for seed in range(episodes):
        goal = goals[seed % len(goals)]
        obs, info = env.reset(seed=seed, options={"goal": goal})
        expert.reset()
        steps, done = 0, False
        while not done:
            obs, _, terminated, truncated, info = env.step(expert.act(obs))
            steps, done = steps + 1, terminated or truncated
        successes.append(info["is_success"])
        lengths.append(steps)
        if not info["is_success"]:
            failures[seed] = sim_envs.goal_name(goal)
    env.close()
    return float(np.mean(successes)), lengths, failures


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--layout", default="grid")
    args = parser.parse_args()
    print(f"{'env':28s} {'layout':8s} {'success':>8s} {'steps mean':>10s} {'max':>4s}  failures (seed: goal)")
    for env_id in sim_envs.ENV_IDS:
        try:
            rate, lengths, failures = run(env_id, args.episodes, layout=args.layout)
        except ValueError as err:  # layout not supported by this env
            print(f"{env_id:28s} {args.layout:8s} skipped: {err}")
            continue
        print(
            f"{env_id:28s} {args.layout:8s} {rate:8.1%} {np.mean(lengths):10.1f} {max(lengths):4d}  "
            f"{failures or '-'}"
        )


if __name__ == "__main__":
    main()
