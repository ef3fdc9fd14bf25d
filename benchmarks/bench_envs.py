"""Env throughput per process: steps/s with RGB-D rendering vs physics only, measured in the same run.

    MUJOCO_GL=egl python benchmarks/bench_envs.py [--steps 3000] [--size 160x120]

Each env runs random bang-bang actions through the registered (TimeLimit-wrapped) env, resetting when an
episode ends; the rendered run reads RGB and depth from one render per step.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import sim_envs  # noqa: E402


def steps_per_second(env_id: str, steps: int, render_images: bool, width: int, height: int) -> float:
    env = gym.make(env_id, render_images=render_images, image_width=width, image_height=height)
    rng = np.random.default_rng(0)
    shape = env.action_space.shape
    actions = np.sign(rng.uniform(-1, 1, (steps,) + shape)).astype(np.float32) * env.action_space.high
    env.reset(seed=0)
    for a in actions[:50]:  # warm-up: GL context creation, first-call overheads
        env.step(a)
    env.reset(seed=1)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--size", default="160x120", help="image WIDTHxHEIGHT")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    print(f"{'env':28s} {'RGB-D steps/s':>14s} {'physics steps/s':>16s} {'ratio':>7s}")
    for env_id in sim_envs.ENV_IDS:
        physics = steps_per_second(env_id, args.steps, False, width, height)
        rendered = steps_per_second(env_id, args.steps, True, width, height)
        print(f"{env_id:28s} {rendered:14.0f} {physics:16.0f} {rendered / physics:7.2f}")


if __name__ == "__main__":
    main()
