"""Helpers for the experiments tests: hand-made results.jsonl lines shaped like `paramskill-sweep`'s."""

from __future__ import annotations

import pytest

from experiments.sweep import GOALS


def _line(
    tau: str,
    subset: list[str],
    success: dict[str, float] | None = None,
    *,
    subset_index: int | None = 0,
    env: str = "button2d",
    steps: int = 1500,
    train_s: float = 200.0,
    eval_s: float = 40.0,
    batch_size: int = 32,
) -> dict:
    """A results line; ``success`` defaults to 100% on seen goals and 0% on unseen ones."""
    if success is None:
        success = {g: 100.0 if g in subset else 0.0 for g in GOALS}
    seen = [success[g] for g in subset]
    unseen = [success[g] for g in GOALS if g not in subset]
    return {
        "run_id": f"{env}_{tau}_k{len(subset)}_{'-'.join(subset)}_steps{steps}",
        "env": env,
        "tau": tau,
        "goal_repr": "index" if tau in ("ablated", "act", "diffusion") else tau,
        "k": len(subset),
        "subset": sorted(subset),
        "subset_index": subset_index,
        "informative": False,
        "seed": 0,
        "steps": steps,
        "episodes_per_goal": 50,
        "train_episodes": 50 * len(subset),
        "eval_episodes": 10,
        "size": "cpu",
        "success": success,
        "eval_n_episodes": {g: 10 for g in GOALS},
        "overall": sum(success.values()) / len(success),
        "seen": sum(seen) / len(seen),
        "unseen": sum(unseen) / len(unseen) if unseen else float("nan"),
        "record_s": 60.0,
        "train_s": train_s,
        "eval_s": eval_s,
        "started_at": "2026-12-12T10:00:00+00:00",
        "finished_at": "2026-12-12T10:04:00+00:00",
        "preset": f"configs/{env}_{tau}_cpu.json",
        "preset_config": {"batch_size": batch_size, "steps": steps},
        "train_args": [],
        "commands": {"record": ["paramskill-record"], "train": "lerobot-train", "eval": "lerobot-eval"},
        "sweep_command": "paramskill-sweep --out outputs/sweep/test",
        "dataset": {"repo_id": f"paramskill/sweep_{env}_{tau}", "root": f"outputs/sweep/test/datasets/{tau}"},
        "host": {"cpus": 2},
    }


@pytest.fixture
def make_line():
    return _line
