"""The main job (`make demo`): record -> lerobot-train -> lerobot-eval on unseen goals, 2D button grid.

It runs the same commands a user would type, prints each one first, and ends with the goal grid (seen goals
marked), the unseen-goal success, a heat-map PNG and a rollout video. Steps whose output already exists are
skipped, so an interrupted run continues where it stopped; `--fresh` starts over.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

from lerobot_paramskill.cpu_share import CpuShare
from lerobot_paramskill.results import GoalGridResult

CONFIGS = Path(__file__).resolve().parent.parent / "configs"
REPO_ID = "paramskill/demo_button2d_index"
# Three goals spanning both grid axes: index tau must then extrapolate to the six others.
TRAIN_GOALS = "r0c0,r0c2,r2c0"
IMAGE_WIDTH, IMAGE_HEIGHT = 80, 60  # the CPU preset's camera size


def _bin(name: str) -> str:
    return str(Path(sys.executable).with_name(name))


def _run(step: str, cmd: list[str]) -> float:
    print(f"\n=== {step} ===\n$ {shlex.join(cmd)}", flush=True)
    start = time.monotonic()
    # One run on all the cores, without oversubscribing them (the user's own settings win).
    subprocess.run(cmd, check=True, env={**CpuShare.of(1).env, **os.environ})
    return time.monotonic() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="paramskill-demo", description=__doc__)
    parser.add_argument("--output-dir", type=Path, default=Path("outputs/demo"))
    parser.add_argument("--episodes-per-goal", type=int, default=50)
    # The main job trains the paper's way (2000 steps of 64 at lr 5e-4), not the sweep's cheaper preset
    # (1000 of 32 at 2e-3): measured on these 3 goals, the preset lost r2c2 (10%) and 2000 steps of it lost
    # the seen r2c0 (5%), while this recipe reached 100%, 100% and 93.3% of unseen goals in its three runs.
    parser.add_argument("--steps", type=int, default=2000, help="training steps (default 2000)")
    parser.add_argument("--batch-size", type=int, default=64)
    parser.add_argument("--lr", type=float, default=5e-4, help="NovoGrad learning rate (default 5e-4)")
    parser.add_argument("--eval-episodes", type=int, default=20, help="evaluation episodes per goal")
    parser.add_argument("--fresh", action="store_true", help="delete earlier demo outputs first")
    args = parser.parse_args(argv)

    out: Path = args.output_dir
    if args.fresh and out.exists():
        shutil.rmtree(out)
    dataset, train, evaluation = out / "dataset", out / "train", out / "eval"
    timings: dict[str, float] = {}

    record_cmd = [
        _bin("paramskill-record"),
        "--env",
        "button2d",
        "--goals",
        TRAIN_GOALS,
        "--episodes-per-goal",
        str(args.episodes_per_goal),
        "--repo-id",
        REPO_ID,
        "--root",
        str(dataset),
    ]
    if dataset.exists():
        record_cmd.append("--resume")
    timings["record"] = _run("1/3 record demonstrations of 3 of the 9 goals", record_cmd)

    model = train / "checkpoints" / "last" / "pretrained_model"
    if not model.exists():
        if train.exists():  # an interrupted training run: lerobot-train refuses an existing output dir
            shutil.rmtree(train)
        timings["train"] = _run(
            "2/3 train ParamSkill with lerobot-train",
            [
                _bin("lerobot-train"),
                f"--config_path={CONFIGS / 'button2d_index_cpu.json'}",
                f"--dataset.repo_id={REPO_ID}",
                f"--dataset.root={dataset}",
                f"--output_dir={train}",
                f"--num_workers={CpuShare.of(1).num_workers}",
                f"--steps={args.steps}",
                f"--batch_size={args.batch_size}",
                f"--policy.optimizer_lr={args.lr}",
                "--env_eval_freq=0",  # step 3 evaluates every goal; no sim eval inside training
                "--policy.push_to_hub=false",
            ],
        )

    if evaluation.exists():
        shutil.rmtree(evaluation)
    timings["eval"] = _run(
        "3/3 evaluate on all 9 goals with lerobot-eval",
        [
            _bin("lerobot-eval"),
            f"--policy.path={model}",
            "--env.type=paramskill_button2d",
            f"--env.image_width={IMAGE_WIDTH}",
            f"--env.image_height={IMAGE_HEIGHT}",
            f"--eval.n_episodes={args.eval_episodes}",
            "--eval.batch_size=10",
            "--eval.use_async_envs=false",
            f"--output_dir={evaluation}",
            "--policy.device=cpu",
        ],
    )

    eval_info = json.loads((evaluation / "eval_info.json").read_text())
    result = GoalGridResult.from_eval_info(eval_info, TRAIN_GOALS.split(","))
    heatmap = result.save_heatmap(out / "goal_grid.png", "ParamSkill, index tau, trained on 3 of 9 goals")
    print("\n=== result: success per goal (2D button grid) ===")
    print(result.table())
    videos = sorted((evaluation / "videos").glob("*/*.mp4"))
    print(f"\nheat-map: {heatmap}")
    if videos:
        print(f"rollout video (an unseen goal): {_unseen_video(videos, result)}")
    print("time: " + ", ".join(f"{k} {v / 60:.1f} min" for k, v in timings.items()))
    return 0


def _unseen_video(videos: list[Path], result: GoalGridResult) -> Path:
    for video in videos:
        if video.parent.name.split("_")[0] in result.unseen:
            return video
    return videos[0]


if __name__ == "__main__":
    sys.exit(main())
