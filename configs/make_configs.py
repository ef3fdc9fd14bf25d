"""Writes the `lerobot-train --config_path=configs/<env>_<tau>_<size>.json` presets (run after editing).

Each preset is a partial LeRobot TrainPipelineConfig: the dataset is given on the command line
(`--dataset.repo_id=... --dataset.root=...`), recorded with the same env, `--goal-repr` and image size.

- `cpu`: 80x60 images (record with `--image-width 80 --image-height 60`), the CPU vision preset and our
  changes to the paper's network (goal-relative control inputs, a linear tau -> final-pose path, and on the
  2D grid a control module without image features); minutes on a 2-core machine.
- `paper`: the paper's network, 160x120 images and 50 epochs of 9 goals x 100 demos; for a GPU.
- tau variants: `index`, `pixel`, `onehot` (record with that `--goal-repr`) and `ablated` (no goal input,
  the paper's baseline; any recording).
- peers `button2d_act_cpu` and `button2d_diffusion_cpu`: LeRobot's own ACT and Diffusion Policy given index
  tau as `observation.environment_state` (record with `--goal-env-state`) and the RGB camera (both take
  every image feature as a camera, and a 1-channel depth map breaks their ResNet), trained from scratch
  (`pretrained_backbone_weights: null`: offline, and the scenes are not ImageNet's).
"""

from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
ENVS = {"button2d": "buttons", "button": "buttons", "peg": "peg"}  # env -> loss preset of the paper
TAUS = ("index", "pixel", "onehot", "ablated")

SIZES = {
    "cpu": {
        "vision_preset": "cpu",
        "image": (80, 60),
        # (steps, batch size, NovoGrad lr). The 2D grid trains 1000 steps of 32 at lr 2e-3: 100% on all 9
        # goals from 3 (both subsets tried), in half the time of 2000 x 64 at the paper's 5e-4. The 3D
        # panel needs 4000 steps of 64 to reach its far corner (80% -> 97% unseen from 3 goals).
        "train": {"button2d": (1000, 32, 2e-3), "button": (4000, 64, 5e-4), "peg": (2000, 64, 5e-4)},
        "network": {"control_relative_goal": True, "aux_goal_skip": True, "aux_use_goal": False},
        # On the 2D grid the control module does without the image features (vision still predicts the
        # final pose): 100% on all 9 goals from all 9 with pixel tau, where it reached 44% with them.
        # The panel and the peg keep them until measured.
        "network_by_env": {"button2d": {"control_sees_features": False}},
    },
    "paper": {
        "vision_preset": "paper",
        "image": (160, 120),
        "train": dict.fromkeys(ENVS, (15000, 64, 5e-4)),
        "network": {},
    },
}


def _training(steps: int, batch_size: int) -> dict:
    """The training-loop part of a preset."""
    return {
        "batch_size": batch_size,
        "steps": steps,
        # One worker: on 2 cores more workers take the training loop's cores (368 vs 584 samples/s with
        # OMP_NUM_THREADS=1; see experiments/sweep.py CpuShare).
        "num_workers": 1,
        "log_freq": 250,
        "save_freq": steps,
        "env_eval_freq": steps,
        "eval": {"n_episodes": 10, "batch_size": 10, "use_async_envs": False},
        "wandb": {"enable": False},
    }


def preset(env: str, tau: str, size: str) -> dict:
    spec = SIZES[size]
    width, height = spec["image"]
    steps, batch_size, lr = spec["train"][env]
    return {
        "policy": {
            "type": "paramskill",
            "vision_preset": spec["vision_preset"],
            "loss_preset": ENVS[env],
            "use_goal": tau != "ablated",
            **spec["network"],
            **spec.get("network_by_env", {}).get(env, {}),
            "optimizer_lr": lr,
            "push_to_hub": False,
        },
        "env": {
            "type": f"paramskill_{env}",
            "goal_repr": "index" if tau == "ablated" else tau,
            "image_width": width,
            "image_height": height,
        },
        **_training(steps, batch_size),
    }


# Peers: (policy settings, steps, batch size). Action chunks are sized to the 60-step episodes of the grid
# (ACT's default chunk of 100 is longer than an episode), the Diffusion U-Net is shrunk 4x for a CPU, and both
# train on the same ~32k samples as the ParamSkill CPU preset (1000 x 32).
PEERS = {
    "act": (
        {"chunk_size": 10, "n_action_steps": 10, "optimizer_lr": 1e-4, "optimizer_lr_backbone": 1e-4},
        4000,
        8,
    ),
    "diffusion": (
        {
            "n_obs_steps": 2,
            "horizon": 16,
            "n_action_steps": 8,
            "drop_n_last_frames": 7,
            "down_dims": [128, 256, 512],
            "use_group_norm": True,
            "num_inference_steps": 10,
        },
        4000,
        8,
    ),
}
PEER_ENV = "button2d"
PEER_HISTORY = 5  # EE positions in observation.state (record/dataset_spec.py HISTORY_LENGTH)


def peer_preset(policy: str) -> dict:
    settings, steps, batch_size = PEERS[policy]
    width, height = SIZES["cpu"]["image"]
    ee_dim, goal_dim = 2, 2  # the 2D grid: planar EE, index tau (row, col)
    return {
        "policy": {
            "type": policy,
            **settings,
            "pretrained_backbone_weights": None,
            "input_features": {
                "observation.images.rgb": {"type": "VISUAL", "shape": [3, height, width]},
                "observation.state": {"type": "STATE", "shape": [PEER_HISTORY * ee_dim]},
                "observation.environment_state": {"type": "ENV", "shape": [goal_dim]},
            },
            "push_to_hub": False,
        },
        "env": {
            "type": f"paramskill_{PEER_ENV}",
            "goal_repr": "index",
            "image_width": width,
            "image_height": height,
        },
        **_training(steps, batch_size),
    }


def all_presets() -> dict[str, dict]:
    presets = {f"{e}_{t}_{s}.json": preset(e, t, s) for e in ENVS for t in TAUS for s in SIZES}
    presets.update({f"{PEER_ENV}_{p}_cpu.json": peer_preset(p) for p in PEERS})
    return presets


if __name__ == "__main__":
    for name, config in all_presets().items():
        (HERE / name).write_text(json.dumps(config, indent=2) + "\n")
    print(f"wrote {len(all_presets())} presets to {HERE}")
