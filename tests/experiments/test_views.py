"""Subset-statistics views of a real (tiny) recording: the statistics are the subset's, the data is shared."""

from __future__ import annotations

import glob

import numpy as np
import pandas as pd
import pytest
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from experiments.views import make_view, subset_stats
from record.goal_episodes import episodes_by_goal, load_metadata
from record.recorder import RecordConfig, record

REPO_ID = "paramskill/views_test"


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    root = tmp_path_factory.mktemp("views") / "ds"
    record(
        RecordConfig(
            env="button2d",
            repo_id=REPO_ID,
            root=root,
            goals="r0c0,r2c2",
            episodes_per_goal=2,
            image_width=80,
            image_height=60,
            progress=False,
        )
    )
    return root


def _frames(root, episodes: list[int]) -> pd.DataFrame:
    frames = pd.concat(pd.read_parquet(f) for f in sorted(glob.glob(str(root / "data" / "**" / "*.parquet"))))
    return frames[frames["episode_index"].isin(episodes)]


def test_subset_stats_are_those_of_the_subset_frames(recording):
    episodes = episodes_by_goal(load_metadata(REPO_ID, recording))["r0c0"]
    stats = subset_stats(REPO_ID, recording, episodes)
    frames = _frames(recording, episodes)
    for key in ("observation.state", "action"):
        values = np.stack(frames[key].to_numpy())
        np.testing.assert_allclose(stats[key]["mean"], values.mean(axis=0), rtol=1e-5, atol=1e-7)
        np.testing.assert_allclose(stats[key]["std"], values.std(axis=0), rtol=1e-4, atol=1e-7)
        np.testing.assert_allclose(stats[key]["min"], values.min(axis=0), rtol=1e-6)
        assert int(np.asarray(stats[key]["count"]).reshape(-1)[0]) == len(frames)
    whole = load_metadata(REPO_ID, recording).stats
    assert not np.allclose(stats["observation.state"]["mean"], whole["observation.state"]["mean"])
    assert set(whole) <= set(stats)  # every feature keeps statistics


def test_a_view_trains_on_the_recording_with_the_subset_stats(recording, tmp_path):
    episodes = episodes_by_goal(load_metadata(REPO_ID, recording))["r2c2"]
    before = (recording / "meta" / "stats.json").read_text()
    stats = subset_stats(REPO_ID, recording, episodes)
    view = make_view(recording, tmp_path / "view", stats)
    make_view(recording, view, stats)  # rebuilding an existing view is fine
    dataset = LeRobotDataset(REPO_ID, root=view, episodes=episodes)
    np.testing.assert_allclose(
        np.asarray(dataset.meta.stats["observation.state"]["mean"]),
        stats["observation.state"]["mean"],
        rtol=1e-6,
    )
    assert len(dataset) == len(_frames(recording, episodes))
    assert dataset[0]["observation.images.rgb"].shape == (3, 60, 80)
    assert (recording / "meta" / "stats.json").read_text() == before  # the recording is untouched
