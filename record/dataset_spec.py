"""What a ParamSkill dataset holds: LeRobot features built from an environment, and its recording metadata.

The recording metadata (env, goal representation, layout, goals, the goal space used to normalise tau) lives
in the ``info`` block of the ``observation.goal_param`` feature in ``meta/info.json``: LeRobot drops unknown
top-level keys of ``info.json`` when it rewrites the file, but keeps a feature's ``info`` dict.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np

GOAL_KEY = "observation.goal_param"
# LeRobot's key for non-proprioceptive state: ACT and Diffusion Policy read the goal from it.
ENV_STATE_KEY = "observation.environment_state"
AUX_TARGET_KEY = "final_ee_pos"  # not `observation.*`: a training target, never a policy input
HISTORY_LENGTH = 5
_AXES = ("x", "y", "z")


@dataclass(frozen=True)
class RecordingInfo:
    """The recording settings a dataset was made with; stored in ``meta/info.json``."""

    env: str
    gym_id: str
    goal_repr: str
    layout: str
    visual: str
    goals: list[str]
    goal_tasks: dict[str, str]
    goal_space_low: list[float]
    goal_space_high: list[float]
    goal_env_state: bool = False  # tau also written as `observation.environment_state`

    def matches(self, other: RecordingInfo) -> list[str]:
        """Names of the settings in which ``other`` differs (empty when a resume is safe)."""
        keys = ("env", "goal_repr", "layout", "visual", "goals", "goal_env_state")
        return [k for k in keys if getattr(self, k) != getattr(other, k)]


def build_features(env: gym.Env, info: RecordingInfo, use_videos: bool) -> dict[str, dict]:
    """LeRobot features for the episodes of ``env`` (its observation and action spaces decide the shapes)."""
    spaces = env.observation_space
    height, width, _ = spaces["pixels"]["rgb"].shape
    ee_dim = env.action_space.shape[0]
    visual_dtype = "video" if use_videos else "image"
    image_names = ["height", "width", "channels"]
    axes = _AXES[:ee_dim]
    history_names = [
        f"{axis}_t-{lag}" if lag else f"{axis}_t" for lag in range(HISTORY_LENGTH) for axis in axes
    ]
    features = {
        "observation.images.rgb": {"dtype": visual_dtype, "shape": (height, width, 3), "names": image_names},
        "observation.images.depth": {
            "dtype": visual_dtype,
            "shape": (height, width, 1),
            "names": image_names,
            "info": {"is_depth_map": True, "depth_unit": "m"},
        },
        "observation.state": {"dtype": "float32", "shape": (len(history_names),), "names": history_names},
        GOAL_KEY: {
            "dtype": "float32",
            "shape": spaces["goal_param"].shape,
            "names": list(env.unwrapped.goal_param_names),
            "info": {"paramskill": asdict(info)},
        },
        "action": {"dtype": "float32", "shape": (ee_dim,), "names": [f"v{axis}" for axis in axes]},
        AUX_TARGET_KEY: {"dtype": "float32", "shape": (ee_dim,), "names": list(axes)},
        "next.reward": {"dtype": "float32", "shape": (1,), "names": None},
        "next.done": {"dtype": "bool", "shape": (1,), "names": None},
        "next.success": {"dtype": "bool", "shape": (1,), "names": None},
    }
    if info.goal_env_state:
        goal = features[GOAL_KEY]
        features[ENV_STATE_KEY] = {"dtype": "float32", "shape": goal["shape"], "names": goal["names"]}
    return features


def recording_info_of(features: dict[str, dict]) -> RecordingInfo:
    """Read back the recording settings of a dataset from its features (``dataset.meta.features``)."""
    try:
        return RecordingInfo(**features[GOAL_KEY]["info"]["paramskill"])
    except (KeyError, TypeError) as err:
        raise ValueError(
            f"This dataset was not recorded by paramskill-record: its '{GOAL_KEY}' feature carries no "
            "paramskill recording info. Record it with `paramskill-record`, or pass the goal space to the "
            "policy yourself (--policy.goal_low/--policy.goal_high)."
        ) from err


def episode_frames(
    observations: list[dict],
    actions: list[np.ndarray],
    outcomes: list[dict],
    final_ee_pos: np.ndarray,
    task: str,
    goal_env_state: bool = False,
) -> list[dict]:
    """One expert rollout as ``add_frame`` dicts: observation and action at t, then the step's results.

    ``goal_env_state``: also write tau under ``observation.environment_state``.
    """
    final = np.asarray(final_ee_pos, dtype=np.float32)
    frames = [
        {
            "observation.images.rgb": obs["pixels"]["rgb"],
            "observation.images.depth": obs["depth"],
            "observation.state": obs["agent_pos"].astype(np.float32),
            GOAL_KEY: obs["goal_param"].astype(np.float32),
            "action": np.asarray(action, dtype=np.float32),
            AUX_TARGET_KEY: final,
            "next.reward": np.array([outcome["reward"]], dtype=np.float32),
            "next.done": np.array([outcome["done"]], dtype=bool),
            "next.success": np.array([outcome["success"]], dtype=bool),
            "task": task,
        }
        for obs, action, outcome in zip(observations, actions, outcomes, strict=True)
    ]
    if goal_env_state:
        for frame in frames:
            frame[ENV_STATE_KEY] = frame[GOAL_KEY]
    return frames
