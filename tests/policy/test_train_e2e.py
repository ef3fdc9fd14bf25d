"""`lerobot-train --policy.type=paramskill` end to end on a tiny fixture dataset (slow)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from conftest import REPO_ID
from lerobot.datasets import LeRobotDataset
from lerobot.policies.factory import make_pre_post_processors

from lerobot_paramskill.modeling_paramskill import ParamSkillPolicy

LEROBOT_TRAIN = Path(sys.executable).parent / "lerobot-train"


def _dataset_loss(checkpoint: Path, dataset: LeRobotDataset) -> float:
    policy = ParamSkillPolicy.from_pretrained(checkpoint)
    pre, _ = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    losses = []
    with torch.no_grad():
        for raw in torch.utils.data.DataLoader(dataset, batch_size=len(dataset)):
            losses.append(policy.forward(pre(raw))[0].item())
    return sum(losses) / len(losses)


@pytest.mark.slow
def test_lerobot_train_writes_checkpoint_and_loss_decreases(dataset_root, tmp_path):
    out = tmp_path / "train"
    cmd = [
        str(LEROBOT_TRAIN),
        "--policy.type=paramskill",
        f"--dataset.repo_id={REPO_ID}",
        f"--dataset.root={dataset_root}",
        "--steps=20",
        "--batch_size=8",
        "--policy.push_to_hub=false",
        f"--output_dir={out}",
        "--save_freq=5",
        "--log_freq=5",
        "--num_workers=0",
    ]
    env = dict(os.environ, HF_HUB_OFFLINE="1")
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
    assert result.returncode == 0, result.stderr[-4000:]
    assert "arccos_loss" in result.stderr + result.stdout  # every loss term is logged

    ckpts = out / "checkpoints"
    final = ckpts / "000020" / "pretrained_model"
    assert (final / "model.safetensors").is_file() and (final / "config.json").is_file()
    assert (ckpts / "000020" / "training_state" / "optimizer_state.safetensors").is_file()

    dataset = LeRobotDataset(REPO_ID, root=dataset_root)
    early = _dataset_loss(ckpts / "000005" / "pretrained_model", dataset)
    late = _dataset_loss(final, dataset)
    assert late < early, (early, late)
