"""A training subset's own normalisation statistics, without copying the recording.

`lerobot-train --dataset.episodes=[...]` trains on the chosen episodes but normalises state and action with
the statistics of the WHOLE dataset (``meta/stats.json``): trained on 3 goals of a recording of all 9, the
policy would still be told where the other 6 goals' trajectories lie. A view is a folder that links to a
recording's files and holds a ``meta/stats.json`` aggregated (with LeRobot's own `aggregate_stats`) from the
per-episode statistics of the subset only, which is what a recording of just those goals would carry.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path

import numpy as np

STATS_FILE = "stats.json"


def subset_stats(repo_id: str, root: Path, episodes: Sequence[int]) -> dict[str, dict[str, np.ndarray]]:
    """Statistics of ``episodes`` alone, from the per-episode stats LeRobot stores in ``meta/episodes``.

    Features without per-episode statistics keep the dataset's.

    Raises:
        ValueError: an episode is not in the dataset, or the dataset stores no per-episode statistics.
    """
    import pyarrow.parquet as pq
    from lerobot.datasets.compute_stats import aggregate_stats
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    # LeRobotDatasetMetadata.episodes drops the `stats/...` columns: read the parquet files themselves.
    files = sorted((Path(root) / "meta" / "episodes").glob("*/*.parquet"))
    rows: dict[int, dict] = {}
    for file in files:
        for row in pq.read_table(file).to_pylist():
            rows[int(row["episode_index"])] = row
    missing = [int(e) for e in episodes if int(e) not in rows]
    if missing:
        raise ValueError(f"episodes {missing} are not in {root}")
    per_episode = []
    for episode in episodes:
        stats: dict[str, dict[str, np.ndarray]] = {}
        for column, value in rows[int(episode)].items():
            if column.startswith("stats/") and value is not None:
                _, feature, stat = column.split("/", 2)
                stats.setdefault(feature, {})[stat] = np.asarray(value, dtype=np.float64)
        per_episode.append(stats)
    if not any(per_episode):
        raise ValueError(f"{root} stores no per-episode statistics in meta/episodes")
    aggregated = aggregate_stats(per_episode)
    whole = LeRobotDatasetMetadata(repo_id, root=root).stats or {}
    return {**whole, **aggregated}


def make_view(source: Path, view: Path, stats: dict) -> Path:
    """A dataset folder at ``view`` linking to everything in ``source`` except its statistics."""
    from lerobot.datasets.io_utils import write_stats

    source, view = Path(source).resolve(), Path(view)
    if view.exists() or view.is_symlink():
        shutil.rmtree(view)
    (view / "meta").mkdir(parents=True)
    for item in source.iterdir():
        if item.name != "meta":
            (view / item.name).symlink_to(item)
    for item in (source / "meta").iterdir():
        if item.name != STATS_FILE:
            (view / "meta" / item.name).symlink_to(item)
    write_stats(stats, view)
    return view
