"""Tiny synthetic LeRobotDatasets with the ParamSkill data contract.

Each episode moves the end effector in a straight line from a random start towards the goal selected by
tau = (row, col) on a 3x3 grid, at constant speed, then rests; the goal square is drawn into the RGB image.
The velocity is therefore a learnable function of (position history, tau).
"""

from pathlib import Path

import numpy as np
import pytest
import torch
from lerobot.datasets import LeRobotDataset

H, W = 120, 160
HISTORY = 5
DT = 0.1
SPEED = 0.2  # m/s
GOAL_LOW, GOAL_HIGH = [0.0, 0.0], [2.0, 2.0]
REPO_ID = "paramskill_tests/synthetic"


def goal_position(row: float, col: float) -> np.ndarray:
    return np.array([0.4 + 0.1 * col, -0.1 + 0.1 * row, 0.2], dtype=np.float32)


def make_features(with_depth: bool = True, with_goal_space: bool = True) -> dict:
    features = {
        "observation.images.rgb": {
            "dtype": "image",
            "shape": (H, W, 3),
            "names": ["height", "width", "channels"],
        },
        "observation.state": {"dtype": "float32", "shape": (3 * HISTORY,), "names": None},
        "observation.goal_param": {"dtype": "float32", "shape": (2,), "names": ["row", "col"]},
        "action": {"dtype": "float32", "shape": (3,), "names": ["vx", "vy", "vz"]},
        "final_ee_pos": {"dtype": "float32", "shape": (3,), "names": ["x", "y", "z"]},
    }
    if with_goal_space:  # where paramskill-record stores the whole goal space
        features["observation.goal_param"]["info"] = {
            "paramskill": {"goal_space_low": GOAL_LOW, "goal_space_high": GOAL_HIGH}
        }
    if with_depth:
        features["observation.images.depth"] = {
            "dtype": "image",
            "shape": (H, W, 1),
            "names": ["height", "width", "channels"],
            "info": {"is_depth_map": True, "depth_unit": "m"},
        }
    return features


def build_dataset(
    root: Path,
    goals: list[tuple[int, int]],
    episodes_per_goal: int = 2,
    frames: int = 12,
    with_depth: bool = True,
    seed: int = 0,
    write_goal_space: bool = True,
) -> Path:
    """Record a synthetic dataset at `root`, with the goal space as paramskill-record writes it."""
    rng = np.random.default_rng(seed)
    ds = LeRobotDataset.create(
        REPO_ID, fps=10, features=make_features(with_depth, write_goal_space), root=root, use_videos=False
    )
    for row, col in goals:
        goal = goal_position(row, col)
        for _ in range(episodes_per_goal):
            pos = goal + rng.uniform(-0.15, 0.15, size=3).astype(np.float32)
            positions, actions = [], []
            for _ in range(frames):
                delta = goal - pos
                dist = float(np.linalg.norm(delta))
                vel = delta / dist * min(SPEED, dist / DT) if dist > 1e-6 else np.zeros(3, np.float32)
                positions.append(pos.copy())
                actions.append(vel.astype(np.float32))
                pos = (pos + vel * DT).astype(np.float32)
            final = positions[-1]
            rgb = np.zeros((H, W, 3), dtype=np.uint8)
            r0, c0 = 20 + 35 * row, 30 + 45 * col
            rgb[r0 : r0 + 20, c0 : c0 + 20, 2] = 255
            for t in range(frames):
                hist = [positions[max(t - i, 0)] for i in range(HISTORY)]  # newest first, padded at t=0
                frame = {
                    "observation.images.rgb": rgb,
                    "observation.state": np.concatenate(hist).astype(np.float32),
                    "observation.goal_param": np.array([row, col], dtype=np.float32),
                    "action": actions[t],
                    "final_ee_pos": final.astype(np.float32),
                    "task": f"press button ({row}, {col})",
                }
                if with_depth:
                    frame["observation.images.depth"] = np.full((H, W, 1), 0.53, dtype=np.float32)
                ds.add_frame(frame)
            ds.save_episode()
    ds.finalize()
    return root


@pytest.fixture(scope="session")
def dataset_root(tmp_path_factory) -> Path:
    """Four corner goals of the 3x3 grid, with depth."""
    root = tmp_path_factory.mktemp("paramskill_ds") / "ds"
    return build_dataset(root, goals=[(0, 0), (0, 2), (2, 0), (2, 2)])


@pytest.fixture(scope="session")
def row_subset_root(tmp_path_factory) -> Path:
    """Goals of row 0 only: tau's row dimension is constant on the training subset."""
    root = tmp_path_factory.mktemp("paramskill_row") / "ds"
    return build_dataset(root, goals=[(0, 0), (0, 1), (0, 2)], episodes_per_goal=1, frames=6, seed=1)


@pytest.fixture(scope="session")
def dataset(dataset_root) -> LeRobotDataset:
    return LeRobotDataset(REPO_ID, root=dataset_root)


@pytest.fixture(scope="session")
def raw_batch(dataset) -> dict:
    """A raw dataloader batch of 8 frames (before LeRobot's preprocessor)."""
    loader = torch.utils.data.DataLoader(
        dataset, batch_size=8, shuffle=True, generator=torch.Generator().manual_seed(0)
    )
    return next(iter(loader))
