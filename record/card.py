"""The dataset card: what was recorded, in words, on the dataset's Hub page and in ``README.md``."""

from __future__ import annotations

from pathlib import Path

from lerobot.datasets.utils import create_lerobot_dataset_card

from record.dataset_spec import RecordingInfo

PAPER = "Learning Deep Parameterized Skills from Demonstration for Re-targetable Visuomotor Control"


def card_kwargs(info: RecordingInfo) -> dict:
    """Keyword arguments for ``create_lerobot_dataset_card`` / ``LeRobotDataset.push_to_hub``."""
    description = (
        f"Scripted-expert demonstrations recorded with `paramskill-record` in the MuJoCo environment "
        f"`{info.gym_id}` (env `{info.env}`), goal representation `{info.goal_repr}`, layout "
        f"`{info.layout}`, visuals `{info.visual}`.\n\nRecorded goals: {', '.join(info.goals)}.\n\n"
        "Each episode reaches one goal and its `task` string names that goal. `observation.goal_param` is "
        "the goal parameter tau; `final_ee_pos` is the episode's final end-effector position, the auxiliary "
        "target of the ParamSkill policy."
    )
    return {
        "tags": ["paramskill", info.env, f"tau-{info.goal_repr}"],
        "dataset_description": description,
        "paper": PAPER,
    }


def write_card(root: Path, info: RecordingInfo, repo_id: str) -> None:
    card = create_lerobot_dataset_card(license="apache-2.0", repo_id=repo_id, **card_kwargs(info))
    card.save(root / "README.md")
