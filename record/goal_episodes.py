"""Turn a subset of goals into the episode list that ``lerobot-train --dataset.episodes=[...]`` takes."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

from record.dataset_spec import recording_info_of
from sim_envs.goals import goal_name, parse_goal


def load_metadata(repo_id: str, root: str | Path | None) -> LeRobotDatasetMetadata:
    return LeRobotDatasetMetadata(repo_id, root=root)


def episodes_by_goal(meta: LeRobotDatasetMetadata) -> dict[str, list[int]]:
    """Episode indices of the dataset grouped by goal name ("r0c2"), in recording order."""
    task_to_goal = {task: goal for goal, task in recording_info_of(meta.features).goal_tasks.items()}
    grouped: dict[str, list[int]] = {}
    for episode_index, tasks in zip(meta.episodes["episode_index"], meta.episodes["tasks"], strict=True):
        for task in tasks:
            grouped.setdefault(task_to_goal[task], []).append(int(episode_index))
    return grouped


def episodes_for_goals(meta: LeRobotDatasetMetadata, goals: Iterable) -> list[int]:
    """Sorted episode indices recorded for ``goals`` (any form `parse_goal` takes).

    Raises:
        ValueError: a goal was not recorded in this dataset (the message lists the recorded ones).
    """
    grouped = episodes_by_goal(meta)
    wanted = [goal_name(parse_goal(goal)) for goal in goals]
    missing = [name for name in wanted if name not in grouped]
    if missing:
        raise ValueError(
            f"Goals {missing} have no episodes in dataset '{meta.repo_id}'; it holds {sorted(grouped)}."
        )
    return sorted(episode for name in wanted for episode in grouped[name])
