"""paramskill-record: real recordings of every env, loaded back with LeRobot."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset

import sim_envs
from record.dataset_spec import AUX_TARGET_KEY, ENV_STATE_KEY, GOAL_KEY, build_features, recording_info_of
from record.goal_episodes import episodes_for_goals, load_metadata
from record.recorder import RecordConfig, episode_seed, make_env, record, recording_info, rollout
from sim_envs.experts import make_expert
from sim_envs.goals import parse_goal

ENVS = sorted(sim_envs.ENV_NAMES)
REPO_ID = "paramskill/test"


def tiny_config(tmp_path: Path, env: str = "button2d", **overrides) -> RecordConfig:
    fields = {"goals": "r0c0,r2c2", "episodes_per_goal": 1, "progress": False, "commit_every_s": 0.0}
    return RecordConfig(env=env, repo_id=REPO_ID, root=tmp_path / env, **{**fields, **overrides})


@pytest.fixture(scope="module", params=ENVS)
def recorded(request, tmp_path_factory):
    """A tiny recording (2 goals x 1 episode) of each environment."""
    config = tiny_config(tmp_path_factory.mktemp("rec"), request.param)
    summary = record(config)
    return config, summary, LeRobotDataset(REPO_ID, root=config.root)


def test_tiny_recording_has_declared_features(recorded):
    config, summary, dataset = recorded
    assert summary.episodes == dataset.meta.total_episodes == 2
    assert summary.frames == len(dataset) > 0
    env = make_env(config)
    declared = build_features(env, recording_info(config, env, [(0, 0), (2, 2)]), use_videos=False)
    env.close()
    frame = dataset[len(dataset) - 1]
    for key, feature in declared.items():
        value = frame[key]
        if feature["dtype"] == "image":
            height, width, channels = feature["shape"]
            assert value.shape == (channels, height, width), key
            assert value.dtype == torch.float32, key
        else:
            shape = tuple(feature["shape"])
            assert tuple(value.shape) == ((), shape)[shape != (1,)], key  # LeRobot returns (1,) as scalars
            expected = torch.bool if feature["dtype"] == "bool" else torch.float32
            assert value.dtype == expected, key
    # The last frame of an expert episode is its successful end, and the aux target is where it ended.
    assert bool(frame["next.success"]) and bool(frame["next.done"])
    ee_dim = dataset.meta.features["action"]["shape"][0]
    torch.testing.assert_close(frame[AUX_TARGET_KEY], frame["observation.state"][:ee_dim], atol=0.05, rtol=0)


def test_recording_metadata_says_what_was_recorded(recorded):
    config, _, dataset = recorded
    info = recording_info_of(dataset.meta.features)
    assert (info.env, info.goal_repr, info.layout, info.goals) == (
        config.env,
        "index",
        "grid",
        ["r0c0", "r2c2"],
    )
    assert (
        len(info.goal_space_low) == len(info.goal_space_high) == dataset.meta.features[GOAL_KEY]["shape"][0]
    )
    assert config.env in (config.root / "README.md").read_text()
    assert sorted(dataset.meta.tasks.index) == sorted(info.goal_tasks[g] for g in info.goals)


def test_depth_round_trips_in_metres(recorded):
    """Replaying episode 0's seed gives the same frames; depth comes back as the same metres (as mm)."""
    config, _, dataset = recorded
    env = make_env(config, [(0, 0)])
    frames, success = rollout(env, make_expert(env), (0, 0), episode_seed(config.seed, (0, 0), 0, 0))
    env.close()
    assert success
    stored = dataset[0]
    depth_m = torch.from_numpy(frames[0]["observation.images.depth"]).permute(2, 0, 1)
    torch.testing.assert_close(stored["observation.images.depth"] / 1000.0, depth_m, atol=1e-5, rtol=1e-6)
    rgb = torch.from_numpy(frames[0]["observation.images.rgb"]).permute(2, 0, 1).float() / 255
    torch.testing.assert_close(stored["observation.images.rgb"], rgb)


def test_goal_subset_to_episode_list(tmp_path):
    config = tiny_config(tmp_path, goals="r0c0,r1c1,r2c2", episodes_per_goal=2)
    record(config)
    meta = load_metadata(REPO_ID, config.root)
    dataset = LeRobotDataset(REPO_ID, root=config.root)
    goal_of_episode = {}
    for i in range(len(dataset)):
        frame = dataset[i]
        goal_of_episode[int(frame["episode_index"])] = tuple(int(v) for v in frame[GOAL_KEY])  # index tau
    for goals in (["r1c1"], ["r0c0", "2,2"]):
        expected = sorted(e for e, g in goal_of_episode.items() if g in {parse_goal(x) for x in goals})
        assert episodes_for_goals(meta, goals) == expected and len(expected) == 2 * len(goals)
    with pytest.raises(ValueError, match="r0c1"):
        episodes_for_goals(meta, ["r0c1"])


def test_existing_root_is_refused_without_resume(tmp_path):
    config = tiny_config(tmp_path)
    record(config)
    before = sorted(p.read_bytes() for p in config.root.rglob("*") if p.is_file())
    with pytest.raises(FileExistsError, match="--resume"):
        record(tiny_config(tmp_path))
    with pytest.raises(ValueError, match="goal_repr"):
        record(tiny_config(tmp_path, goal_repr="pixel", resume=True))
    assert sorted(p.read_bytes() for p in config.root.rglob("*") if p.is_file()) == before


def test_unknown_goal_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="valid goals"):
        record(tiny_config(tmp_path, goals="r7c7"))
    assert not (tmp_path / "button2d").exists()


def _total_episodes(root: Path) -> int:
    try:
        return json.loads((root / "meta" / "info.json").read_text())["total_episodes"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return 0


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["sigint", "sigkill"])
def test_interrupted_recording_loads_and_resumes(tmp_path, sig):
    root = tmp_path / "interrupted"
    args = [sys.executable, "-m", "record", "--env", "button2d", "--repo-id", REPO_ID, "--root", str(root)]
    args += ["--image-width", "80", "--image-height", "60"]  # small frames: the test is about commits
    proc = subprocess.Popen(
        [*args, "--episodes-per-goal", "100", "--commit-every", "0.3"], env=os.environ.copy()
    )
    deadline = time.monotonic() + 120
    while _total_episodes(root) < 3:
        assert proc.poll() is None and time.monotonic() < deadline, (
            "recording ended before it was interrupted"
        )
        time.sleep(0.02)
    proc.send_signal(sig)
    proc.wait(timeout=60)
    interrupted = LeRobotDataset(REPO_ID, root=root)
    kept = interrupted.meta.total_episodes
    assert 3 <= kept < 36
    assert len(interrupted) == interrupted.meta.total_frames
    interrupted[len(interrupted) - 1]  # the last committed frame decodes

    resumed = subprocess.run([*args, "--episodes-per-goal", "4", "--resume"], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    dataset = LeRobotDataset(REPO_ID, root=root)
    assert dataset.meta.total_episodes == 36
    meta = load_metadata(REPO_ID, root)
    assert all(len(episodes_for_goals(meta, [g])) == 4 for g in recording_info_of(meta.features).goals)
    dataset[len(dataset) - 1]


def test_dataset_viz_saves_rrd(recorded, tmp_path):
    config, _, _ = recorded
    viz = Path(sys.executable).with_name("lerobot-dataset-viz")
    out = tmp_path / "rrd"
    cmd = [str(viz), "--repo-id", REPO_ID, "--root", str(config.root), "--episode-index", "0"]
    result = subprocess.run([*cmd, "--save", "1", "--output-dir", str(out)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    (rrd,) = out.glob("*.rrd")
    assert rrd.stat().st_size > 10_000


def test_goal_env_state_writes_tau_where_lerobot_policies_read_it(tmp_path):
    config = tiny_config(tmp_path, goal_env_state=True)
    record(config)
    dataset = LeRobotDataset(REPO_ID, root=config.root)
    feature = dataset.meta.features[ENV_STATE_KEY]
    assert feature["shape"] == dataset.meta.features[GOAL_KEY]["shape"]
    assert recording_info_of(dataset.meta.features).goal_env_state
    for i in (0, len(dataset) - 1):
        torch.testing.assert_close(dataset[i][ENV_STATE_KEY], dataset[i][GOAL_KEY])
    # A resume must not mix frames with and without the key.
    with pytest.raises(ValueError, match="goal_env_state"):
        record(tiny_config(tmp_path, resume=True))


def test_recordings_without_goal_env_state_do_not_hold_the_key(recorded):
    _, _, dataset = recorded
    assert ENV_STATE_KEY not in dataset.meta.features
