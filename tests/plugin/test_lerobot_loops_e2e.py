"""LeRobot's own `lerobot-train` and `lerobot-eval` on the three env types, end to end (slow)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import sim_envs
from lerobot_paramskill.results import GoalGridResult
from record.recorder import RecordConfig, record

pytestmark = pytest.mark.slow
BIN = Path(sys.executable).parent
TRAIN_GOALS = "r0c0,r2c2"


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=1200)
    assert result.returncode == 0, f"{cmd[0]} failed:\n{result.stderr[-4000:]}"
    return result


@pytest.fixture(scope="module", params=sorted(sim_envs.ENV_NAMES))
def trained(request, tmp_path_factory):
    """A tiny dataset of each env and a policy trained on it for a few steps, evaluated in sim meanwhile."""
    name = request.param
    work = tmp_path_factory.mktemp(name)
    repo_id = f"paramskill/e2e_{name}"
    record(
        RecordConfig(
            env=name,
            repo_id=repo_id,
            root=work / "ds",
            goals=TRAIN_GOALS,
            episodes_per_goal=2,
            image_width=80,
            image_height=60,
            progress=False,
        )
    )
    _run(
        [
            str(BIN / "lerobot-train"),
            f"--config_path=configs/{name}_index_cpu.json",
            f"--dataset.repo_id={repo_id}",
            f"--dataset.root={work / 'ds'}",
            f"--output_dir={work / 'train'}",
            "--steps=20",
            "--batch_size=8",
            "--num_workers=0",
            "--save_freq=20",
            "--env_eval_freq=20",
            "--eval.n_episodes=1",
            "--eval.batch_size=1",
            "--env.goals=r1c1",
            "--env.episode_length=10",
        ]
    )
    return name, work


def _eval(name: str, work: Path, out: Path, *extra: str) -> dict:
    _run(
        [
            str(BIN / "lerobot-eval"),
            f"--policy.path={work / 'train/checkpoints/last/pretrained_model'}",
            f"--env.type=paramskill_{name}",
            "--env.image_width=80",
            "--env.image_height=60",
            "--env.episode_length=15",
            f"--output_dir={out}",
            "--policy.device=cpu",
            *extra,
        ]
    )
    return json.loads((out / "eval_info.json").read_text())


def test_train_evaluates_in_simulation_and_writes_a_checkpoint(trained):
    _, work = trained
    assert (work / "train/checkpoints/last/pretrained_model/model.safetensors").exists()
    assert list((work / "train/eval").rglob("*.mp4")), "env_eval_freq produced no eval video"


def test_eval_reports_success_per_goal_with_videos(trained, tmp_path):
    name, work = trained
    info = _eval(
        name,
        work,
        tmp_path / "eval",
        "--eval.n_episodes=2",
        "--eval.batch_size=2",
        "--eval.use_async_envs=false",
    )
    assert sorted(info["per_group"]) == [f"r{r}c{c}" for r in range(3) for c in range(3)]
    assert all(group["n_episodes"] == 2 for group in info["per_group"].values())
    for goal in ("r0c0", "r1c1"):
        assert list((tmp_path / "eval" / "videos" / f"{goal}_0").glob("*.mp4")), goal
    result = GoalGridResult.from_eval_info(info, TRAIN_GOALS.split(","))
    assert result.seen == ["r0c0", "r2c2"] and len(result.unseen) == 7
    assert result.save_heatmap(tmp_path / "grid.png").stat().st_size > 1000


@pytest.mark.parametrize("trained", ["button2d"], indirect=True)
def test_async_eval_with_two_worker_processes(trained, tmp_path):
    name, work = trained
    info = _eval(
        name,
        work,
        tmp_path / "eval",
        "--env.goals=r0c0,r1c1",
        "--eval.n_episodes=2",
        "--eval.batch_size=2",
        "--eval.use_async_envs=true",
    )
    assert sorted(info["per_group"]) == ["r0c0", "r1c1"]
    assert info["overall"]["n_episodes"] == 4
