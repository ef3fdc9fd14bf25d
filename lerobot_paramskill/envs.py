"""LeRobot env types `paramskill_button2d`, `paramskill_button` and `paramskill_peg`.

`create_envs` builds one vector env per goal, named by the goal ("r0c2"), so `lerobot-eval` reports success
per goal in `eval_info.json` and writes videos per goal. The env processor hands the policy depth exactly as
a LeRobotDataset does in training: `observation.images.depth`, (B, 1, H, W) float32 millimetres, and
copies tau to `observation.environment_state`, where LeRobot's own policies (ACT, Diffusion Policy) read a
goal (datasets recorded with `paramskill-record --goal-env-state` hold the same copy).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, ClassVar

import gymnasium as gym
from lerobot.configs import FeatureType, PipelineFeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.processor import ObservationProcessorStep, PolicyProcessorPipeline, ProcessorStepRegistry
from lerobot.utils.constants import ACTION, OBS_ENV_STATE, OBS_IMAGES, OBS_STATE, OBS_STR

import sim_envs
from sim_envs.goals import goal_name, resolve_goals

RGB_KEY = f"{OBS_IMAGES}.rgb"
DEPTH_KEY = f"{OBS_IMAGES}.depth"
GOAL_KEY = f"{OBS_STR}.goal_param"
# Where LeRobot's `preprocess_observation` leaves the env's float `depth` array (passed through unchanged).
RAW_DEPTH_KEY = f"{OBS_STR}.depth"
METRES_TO_MM = 1000.0


@dataclass
@ProcessorStepRegistry.register(name="paramskill_depth_to_dataset_layout")
class DepthToDatasetLayoutStep(ObservationProcessorStep):
    """(B, H, W, 1) metres from the env -> (B, 1, H, W) millimetres under the dataset's depth key."""

    def observation(self, observation: dict[str, Any]) -> dict[str, Any]:
        if RAW_DEPTH_KEY in observation:
            depth = observation.pop(RAW_DEPTH_KEY)
            if depth.dim() == 3:  # a single, unbatched env
                depth = depth.unsqueeze(0)
            observation[DEPTH_KEY] = depth.permute(0, 3, 1, 2).contiguous().float() * METRES_TO_MM
        return observation

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        observation_features = features.get(PipelineFeatureType.OBSERVATION, {})
        if RAW_DEPTH_KEY in observation_features:
            height, width, channels = observation_features.pop(RAW_DEPTH_KEY).shape
            observation_features[DEPTH_KEY] = PolicyFeature(FeatureType.VISUAL, (channels, height, width))
        return features


@dataclass
@ProcessorStepRegistry.register(name="paramskill_goal_as_environment_state")
class GoalAsEnvironmentStateStep(ObservationProcessorStep):
    """Copies tau to `observation.environment_state` (policies that do not use it ignore the key)."""

    def observation(self, observation: dict[str, Any]) -> dict[str, Any]:
        if GOAL_KEY in observation:
            observation[OBS_ENV_STATE] = observation[GOAL_KEY]
        return observation

    def transform_features(
        self, features: dict[PipelineFeatureType, dict[str, PolicyFeature]]
    ) -> dict[PipelineFeatureType, dict[str, PolicyFeature]]:
        observation_features = features.get(PipelineFeatureType.OBSERVATION, {})
        if GOAL_KEY in observation_features:
            observation_features[OBS_ENV_STATE] = observation_features[GOAL_KEY]
        return features


def _make_goal_env(gym_id: str, kwargs: dict) -> gym.Env:
    # Module-level (picklable) so forkserver workers import this module, which registers the gym ids.
    return gym.make(gym_id, **kwargs)


@dataclass
class ParamSkillEnvConfig(EnvConfig):
    """Shared fields of the three ParamSkill env types.

    Attributes:
        goal_repr: Goal parameter tau: "index" (row, col), "pixel" (goal centre in the image) or "onehot".
        layout: Target arrangement: grid, shift, column, scramble or clump (the paper's Fig. 7/8).
        visual: Target objects: "buttons" or "ducks".
        goals: Goals to evaluate, one LeRobot task each: a named set ("all", "corners", ...) or a list
            such as "r0c0,r2c2".
        episode_length: Steps before an episode is truncated.
        image_width: Camera width in pixels (must match the training dataset).
        image_height: Camera height in pixels (must match the training dataset).
    """

    env_name: ClassVar[str]
    fps: int = 10
    goal_repr: str = "index"
    layout: str = "grid"
    visual: str = "buttons"
    goals: str = "all"
    episode_length: int = 80
    image_width: int = 160
    image_height: int = 120
    features: dict[str, PolicyFeature] = field(default_factory=dict)
    features_map: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        probe = gym.make(self.gym_id, **self.gym_kwargs)
        try:
            spaces = probe.observation_space
            self.features = {
                "pixels/rgb": PolicyFeature(FeatureType.VISUAL, spaces["pixels"]["rgb"].shape),
                "depth": PolicyFeature(FeatureType.VISUAL, spaces["depth"].shape),
                "agent_pos": PolicyFeature(FeatureType.STATE, spaces["agent_pos"].shape),
                "goal_param": PolicyFeature(FeatureType.STATE, spaces["goal_param"].shape),
                ACTION: PolicyFeature(FeatureType.ACTION, probe.action_space.shape),
            }
            self._goal_names = [goal_name(g) for g in resolve_goals(self.goals, probe.unwrapped.all_goals)]
        finally:
            probe.close()
        self.features_map = {
            "pixels/rgb": RGB_KEY,
            "depth": DEPTH_KEY,
            "agent_pos": OBS_STATE,
            "goal_param": GOAL_KEY,
            ACTION: ACTION,
        }

    @property
    def gym_id(self) -> str:
        return sim_envs.ENV_NAMES[self.env_name]

    @property
    def package_name(self) -> str:
        return "sim_envs"

    @property
    def gym_kwargs(self) -> dict:
        return {
            "goal_repr": self.goal_repr,
            "layout": self.layout,
            "visual": self.visual,
            "image_width": self.image_width,
            "image_height": self.image_height,
            "max_episode_steps": self.episode_length,
        }

    def create_envs(
        self, n_envs: int, use_async_envs: bool = False
    ) -> dict[str, dict[int, gym.vector.VectorEnv]]:
        """One vector env per goal: {goal name: {0: VectorEnv of n_envs copies}}."""
        use_async = use_async_envs and n_envs > 1
        vector_kwargs: dict[str, Any] = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}
        if use_async:
            vector_kwargs["context"] = "forkserver"
        vector_cls = gym.vector.AsyncVectorEnv if use_async else gym.vector.SyncVectorEnv
        envs = {}
        for name in self._goal_names:
            make_one = functools.partial(_make_goal_env, self.gym_id, {**self.gym_kwargs, "goals": [name]})
            envs[name] = {0: vector_cls([make_one] * n_envs, **vector_kwargs)}
        return envs

    def get_env_processors(self):
        preprocessor = PolicyProcessorPipeline(
            steps=[DepthToDatasetLayoutStep(), GoalAsEnvironmentStateStep()]
        )
        return preprocessor, PolicyProcessorPipeline(steps=[])


@EnvConfig.register_subclass("paramskill_button2d")
@dataclass
class Button2DEnvConfig(ParamSkillEnvConfig):
    """The paper's 2D button grid: a disc stops on one of 3x3 squares."""

    env_name: ClassVar[str] = "button2d"
    episode_length: int = 60


@EnvConfig.register_subclass("paramskill_button")
@dataclass
class ButtonPanelEnvConfig(ParamSkillEnvConfig):
    """The paper's KUKA button panel: press one of a 3x3 section of a 4x4 panel of spring buttons."""

    env_name: ClassVar[str] = "button"
    episode_length: int = 80


@EnvConfig.register_subclass("paramskill_peg")
@dataclass
class PegInsertionEnvConfig(ParamSkillEnvConfig):
    """The paper's MELFA peg insertion into one of a 3x3 grid of holes."""

    env_name: ClassVar[str] = "peg"
    episode_length: int = 100
