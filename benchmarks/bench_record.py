"""Recording throughput: expert rollouts alone vs rollouts written by LeRobot's writer, in one run.

    MUJOCO_GL=egl python benchmarks/bench_record.py [--env button2d] [--episodes 30] [--size 160x120]

For image and video storage it prints frames/s (render + write), seconds per episode, the dataset size on
disk, and the ratio to the rollouts alone, so the share of LeRobot's per-episode save is visible.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from record.recorder import RecordConfig, episode_seed, make_env, record, rollout  # noqa: E402
from sim_envs.experts import make_expert  # noqa: E402


def rollouts_only(config: RecordConfig, episodes: int) -> tuple[int, float]:
    env = make_env(config)
    expert = make_expert(env)
    goals = env.unwrapped.all_goals
    start, frames = time.perf_counter(), 0
    for k in range(episodes):
        episode, _ = rollout(env, expert, goals[k % len(goals)], episode_seed(0, goals[k % len(goals)], k, 0))
        frames += len(episode)
    seconds = time.perf_counter() - start
    env.close()
    return frames, seconds


def disk_mb(root: Path) -> float:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file()) / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--env", default="button2d")
    parser.add_argument("--episodes", type=int, default=36, help="a multiple of 9 (all goals equally)")
    parser.add_argument("--size", default="160x120", help="image WxH")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    per_goal = max(1, args.episodes // 9)
    base = {
        "env": args.env,
        "goals": "all",
        "episodes_per_goal": per_goal,
        "image_width": width,
        "image_height": height,
        "progress": False,
    }
    work = Path(tempfile.mkdtemp(prefix="bench_record_"))
    rows = []
    frames, seconds = rollouts_only(
        RecordConfig(repo_id="bench/r", root=work / "unused", **base), 9 * per_goal
    )
    rollout_fps = frames / seconds
    rows.append(("rollouts only (no writing)", rollout_fps, seconds / (9 * per_goal), float("nan"), 1.0))
    for storage in ("images", "video"):
        config = RecordConfig(
            repo_id=f"bench/{storage}", root=work / storage, use_videos=storage == "video", **base
        )
        summary = record(config)
        rows.append(
            (
                f"recorded, {storage}",
                summary.frames_per_s,
                summary.seconds / summary.episodes,
                disk_mb(config.root),
                summary.frames_per_s / rollout_fps,
            )
        )
    shutil.rmtree(work)
    print(f"\n{args.env}, {width}x{height}, {9 * per_goal} episodes ({frames} frames), {os.cpu_count()} CPUs")
    print(f"{'':30} {'frames/s':>9} {'s/episode':>10} {'disk MB':>8} {'vs rollouts':>12}")
    for name, fps, s_per_ep, mb, ratio in rows:
        print(f"{name:30} {fps:9.0f} {s_per_ep:10.3f} {mb:8.1f} {ratio:12.2f}")


if __name__ == "__main__":
    main()
