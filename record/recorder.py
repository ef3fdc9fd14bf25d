"""Record scripted-expert demonstrations of a `sim_envs` environment into a LeRobotDataset v3."""

from __future__ import annotations

import signal
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import datasets
import gymnasium as gym
import numpy as np
from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from tqdm import tqdm

import sim_envs
from record.card import write_card
from record.checkpoint import CommittingDatasetWriter, recover
from record.dataset_spec import RecordingInfo, build_features, episode_frames, recording_info_of
from record.goal_episodes import episodes_by_goal
from sim_envs.experts import make_expert
from sim_envs.goals import goal_name, resolve_goals

# Give up on a goal after this many failed expert attempts in a row: the expert is broken for it.
MAX_CONSECUTIVE_FAILURES = 50


@dataclass
class RecordConfig:
    """What to record and where (the CLI's flags, one to one)."""

    env: str
    repo_id: str
    root: Path
    goals: str | list = "all"
    episodes_per_goal: int = 100
    goal_repr: str = "index"
    layout: str = "grid"
    visual: str = "buttons"
    seed: int = 0
    use_videos: bool = False
    image_width: int = 160
    image_height: int = 120
    resume: bool = False
    commit_every_s: float = 10.0
    goal_env_state: bool = False
    image_writer_threads: int = 4
    progress: bool = True


@dataclass
class RecordSummary:
    episodes: int = 0
    frames: int = 0
    discarded: int = 0
    seconds: float = 0.0
    interrupted: bool = False
    total_episodes: int = 0
    per_goal: dict[str, int] = field(default_factory=dict)

    @property
    def frames_per_s(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else 0.0

    def table(self) -> str:
        rows = [
            ("episodes recorded", f"{self.episodes}"),
            ("frames recorded", f"{self.frames}"),
            ("discarded (expert failed)", f"{self.discarded}"),
            ("seconds", f"{self.seconds:.1f}"),
            ("frames/s", f"{self.frames_per_s:.0f}"),
            ("episodes in dataset", f"{self.total_episodes}"),
        ]
        width = max(len(name) for name, _ in rows)
        lines = [f"{name:<{width}}  {value}" for name, value in rows]
        if self.interrupted:
            lines.append("interrupted: every finished episode is committed; rerun with --resume to continue")
        return "\n".join(lines)


def make_env(config: RecordConfig, goals: list | None = None) -> gym.Env:
    return gym.make(
        sim_envs.ENV_NAMES[config.env],
        goal_repr=config.goal_repr,
        layout=config.layout,
        visual=config.visual,
        goals=goals,
        image_width=config.image_width,
        image_height=config.image_height,
    )


def recording_info(config: RecordConfig, env: gym.Env, goals: list) -> RecordingInfo:
    base = env.unwrapped
    return RecordingInfo(
        env=config.env,
        gym_id=sim_envs.ENV_NAMES[config.env],
        goal_repr=config.goal_repr,
        layout=config.layout,
        visual=config.visual,
        goals=[goal_name(g) for g in goals],
        goal_tasks={goal_name(g): base.task_description(g) for g in base.all_goals},
        goal_space_low=[float(x) for x in base.goal_space_low],
        goal_space_high=[float(x) for x in base.goal_space_high],
        goal_env_state=config.goal_env_state,
    )


def episode_seed(seed: int, goal: tuple[int, int], episode: int, attempt: int) -> int:
    """The seed of one attempt of the k-th episode of a goal.

    It depends on the goal itself, not on its place in the requested list, so a resumed recording
    re-creates exactly the episodes a full run would, and a goal's demos are the same in any subset.
    """
    return int(np.random.SeedSequence([seed, *goal, episode, attempt]).generate_state(1)[0])


def rollout(env: gym.Env, expert, goal, seed: int, goal_env_state: bool = False) -> tuple[list[dict], bool]:
    """Run the expert for one episode; returns its frames and whether it succeeded."""
    obs, info = env.reset(seed=seed, options={"goal": goal})
    expert.reset()
    observations, actions, outcomes = [], [], []
    while True:
        action = expert.act(obs)
        observations.append(obs)
        actions.append(action)
        obs, reward, terminated, truncated, info = env.step(action)
        outcomes.append({"reward": reward, "done": terminated or truncated, "success": info["is_success"]})
        if terminated or truncated:
            break
    base = env.unwrapped
    task = base.task_description(goal)
    frames = episode_frames(observations, actions, outcomes, base.ee_pos, task, goal_env_state)
    return frames, bool(info["is_success"])


def _check_root(config: RecordConfig, info: RecordingInfo) -> None:
    recover(config.root)
    if not config.root.exists():
        return
    if not config.resume:
        raise FileExistsError(
            f"{config.root} already holds a dataset. Pass --resume to continue recording into it, "
            f"or choose another --root (or delete this one)."
        )
    existing = recording_info_of(LeRobotDatasetMetadata(config.repo_id, root=config.root).features)
    differing = existing.matches(info)
    if differing:
        details = ", ".join(
            f"{k}: dataset {getattr(existing, k)!r} vs requested {getattr(info, k)!r}" for k in differing
        )
        raise ValueError(
            f"Cannot resume {config.root}: it was recorded with different settings ({details}). "
            "Resume with the dataset's settings, or record into another --root."
        )


class _StopRequest:
    """While recording, SIGINT / SIGTERM ask it to stop after the episode under way; a second one stops it
    at once. A KeyboardInterrupt raised inside LeRobot's writer threads' bookkeeping could leave it waiting
    on its image queue."""

    def __init__(self):
        self.requested = False
        self._saved: dict = {}

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self) -> _StopRequest:
        if threading.current_thread() is threading.main_thread():  # signal handlers live there only
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._saved[sig] = signal.getsignal(sig)
                signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._saved.items():
            signal.signal(sig, handler)


def record(config: RecordConfig) -> RecordSummary:
    """Record ``episodes_per_goal`` successful expert episodes for each goal (round-robin over goals)."""
    datasets.disable_progress_bars()  # LeRobot's per-episode `datasets` maps would bury our progress bar
    config.root = Path(config.root)
    probe = make_env(config)
    goals = resolve_goals(config.goals, probe.unwrapped.all_goals)
    info = recording_info(config, probe, goals)
    _check_root(config, info)
    features = build_features(probe, info, config.use_videos)
    fps = probe.metadata["render_fps"]
    probe.close()

    writer_kwargs = {"image_writer_threads": config.image_writer_threads}

    def create(path: Path) -> LeRobotDataset:
        return LeRobotDataset.create(
            config.repo_id,
            fps=fps,
            features=features,
            root=path,
            robot_type=info.gym_id,
            use_videos=config.use_videos,
            **writer_kwargs,
        )

    writer = CommittingDatasetWriter(
        config.repo_id,
        config.root,
        create,
        config.commit_every_s,
        on_commit=lambda root: write_card(root, info, config.repo_id),
        writer_kwargs=writer_kwargs,
    )
    done = Counter({name: len(eps) for name, eps in _existing_episodes(config).items()})
    todo = [(g, k) for k in range(config.episodes_per_goal) for g in goals if k >= done[goal_name(g)]]

    env = make_env(config, goals)
    expert = make_expert(env)
    summary = RecordSummary()
    start = time.monotonic()
    bar = tqdm(total=len(todo), desc=f"recording {config.env}", unit="ep", disable=not config.progress)
    try:
        with _StopRequest() as stop:
            for goal, k in todo:
                if stop.requested:  # finish the episode under way, then commit and stop
                    summary.interrupted = True
                    break
                for attempt in range(MAX_CONSECUTIVE_FAILURES):
                    seed = episode_seed(config.seed, goal, k, attempt)
                    frames, success = rollout(env, expert, goal, seed, config.goal_env_state)
                    if success:
                        break
                    summary.discarded += 1
                else:
                    raise RuntimeError(
                        f"The {config.env} expert failed {MAX_CONSECUTIVE_FAILURES} times in a row on goal "
                        f"{goal_name(goal)}; this is a bug in the expert or the environment."
                    )
                writer.add_episode(frames)
                summary.episodes += 1
                summary.frames += len(frames)
                bar.update(1)
                bar.set_postfix(frames=summary.frames, discarded=summary.discarded)
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        bar.close()
        env.close()
        writer.close()
        summary.seconds = time.monotonic() - start
    if config.root.exists():
        summary.total_episodes = LeRobotDatasetMetadata(config.repo_id, root=config.root).total_episodes
    return summary


def _existing_episodes(config: RecordConfig) -> dict[str, list[int]]:
    if not config.root.exists():
        return {}
    return episodes_by_goal(LeRobotDatasetMetadata(config.repo_id, root=config.root))
