"""Env throughput per process: steps/s with RGB-D rendering vs physics only, measured in the same run.

    MUJOCO_GL=egl python benchmarks/bench_envs.py [--steps 2000] [--repeats 3] [--size 160x120]

Each env runs random bang-bang actions through the registered (TimeLimit-wrapped) env, resetting when an
episode ends; the rendered run reads RGB and depth from one render per step. Best of `--repeats` runs,
by wall clock; the CPU columns (process CPU time, all threads) are less sensitive to other load.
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


def steps_per_second(
    env_id: str, steps: int, render_images: bool, width: int, height: int
) -> tuple[float, float]:
    """(wall-clock steps/s, CPU-time steps/s) of one run."""
    env = gym.make(env_id, render_images=render_images, image_width=width, image_height=height)
    rng = np.random.default_rng(0)
    shape = env.action_space.shape
    actions = np.sign(rng.uniform(-1, 1, (steps,) + shape)).astype(np.float32) * env.action_space.high
    env.reset(seed=0)
    for a in actions[:50]:  # warm-up: GL context creation, first-call overheads
        env.step(a)
    env.reset(seed=1)
    start, cpu_start = time.perf_counter(), time.process_time()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    env.close()
    return steps / wall, steps / cpu


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--size", default="160x120", help="image WIDTHxHEIGHT")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    print(f"{width}x{height}, {args.steps} steps, best of {args.repeats}")
    header = ["RGB-D steps/s", "physics steps/s", "ratio", "RGB-D /CPU-s", "physics /CPU-s"]
    print(f"{'env':28s} " + " ".join(f"{h:>15s}" for h in header))
    for env_id in sim_envs.ENV_IDS:
        best = {}
        for render_images in (False, True):
            runs = [
                steps_per_second(env_id, args.steps, render_images, width, height)
                for _ in range(args.repeats)
            ]
            best[render_images] = max(runs)
        (rendered, rendered_cpu), (physics, physics_cpu) = best[True], best[False]
        row = [
            f"{rendered:.0f}",
            f"{physics:.0f}",
            f"{rendered / physics:.2f}",
            f"{rendered_cpu:.0f}",
            f"{physics_cpu:.0f}",
        ]
        print(f"{env_id:28s} " + " ".join(f"{v:>15s}" for v in row))


if __name__ == "__main__":
    main()
