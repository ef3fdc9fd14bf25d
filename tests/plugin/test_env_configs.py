"""The `paramskill_*` LeRobot env types: factory, features, and train/eval equivalence of observations."""

from __future__ import annotations

import json
from pathlib import Path

import draccus
import numpy as np
import pytest
import torch
from lerobot.configs.train import TrainPipelineConfig
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.envs.factory import make_env, make_env_config
from lerobot.envs.utils import env_to_policy_features, preprocess_observation
from lerobot.policies.factory import make_policy, make_pre_post_processors
from lerobot.utils.constants import OBS_ENV_STATE
from lerobot.utils.feature_utils import dataset_to_policy_features

import lerobot_policy_paramskill  # noqa: F401  (registers the env types, as plugin discovery does)
import sim_envs
from lerobot_paramskill import ParamSkillConfig
from record.recorder import RecordConfig, episode_seed, record, rollout
from record.recorder import make_env as make_record_env
from sim_envs.experts import make_expert

ENV_TYPES = {name: f"paramskill_{name}" for name in sim_envs.ENV_NAMES}
REPO_ID = "paramskill/test_envcfg"
POLICY_INPUTS = (
    "observation.images.rgb",
    "observation.images.depth",
    "observation.state",
    "observation.goal_param",
)


@pytest.fixture(scope="module", params=sorted(ENV_TYPES))
def recorded(request, tmp_path_factory):
    name = request.param
    config = RecordConfig(
        env=name,
        repo_id=REPO_ID,
        root=tmp_path_factory.mktemp("ds") / name,
        goals="r1c1",
        episodes_per_goal=1,
        progress=False,
        image_width=80,
        image_height=60,
    )
    record(config)
    return config, LeRobotDataset(REPO_ID, root=config.root)


def test_env_config_resolves_through_lerobot_factory_with_one_task_per_goal():
    config = make_env_config("paramskill_button", goals="corners", episode_length=30)
    envs = make_env(config, n_envs=2, use_async_envs=False)
    try:
        assert sorted(envs) == ["r0c0", "r0c2", "r2c0", "r2c2"]
        vec = envs["r2c0"][0]
        vec.reset(seed=[0, 1])
        assert vec.call("task_description") == ("press the button at row 2, column 0",) * 2
        assert vec.call("_max_episode_steps") == (30, 30)
    finally:
        for group in envs.values():
            group[0].close()


def test_unknown_goal_in_env_config_is_a_clear_error():
    with pytest.raises(ValueError, match="valid goals"):
        make_env_config("paramskill_button2d", goals="r5c5")


def test_env_features_match_the_recorded_dataset(recorded):
    config, dataset = recorded
    env_config = make_env_config(ENV_TYPES[config.env], image_width=80, image_height=60)
    from_env = env_to_policy_features(env_config)
    from_dataset = dataset_to_policy_features(dataset.meta.features)
    for key in (*POLICY_INPUTS, "action"):
        assert from_env[key].shape == from_dataset[key].shape, key
        assert from_env[key].type == from_dataset[key].type, key


def _as_vector_env_batch(obs: dict) -> dict:
    """The observation a 1-env gymnasium vector env returns (every array with a leading batch axis)."""
    return {
        key: {k: v[None] for k, v in value.items()} if isinstance(value, dict) else value[None]
        for key, value in obs.items()
    }


def test_eval_path_hands_the_policy_what_training_does(recorded):
    """One recorded frame through the dataset (training) and through the env processors (eval)."""
    config, dataset = recorded
    env = make_record_env(config, [(1, 1)])
    frames, _ = rollout(env, make_expert(env), (1, 1), episode_seed(config.seed, (1, 1), 0, 0))
    obs, _ = env.reset(seed=episode_seed(config.seed, (1, 1), 0, 0), options={"goal": (1, 1)})
    env.close()
    assert np.array_equal(obs["pixels"]["rgb"], frames[0]["observation.images.rgb"])

    env_config = make_env_config(ENV_TYPES[config.env], image_width=80, image_height=60)
    env_pre, _ = env_config.get_env_processors()
    evaluated = env_pre(preprocess_observation(_as_vector_env_batch(obs)))
    trained = {key: value.unsqueeze(0) for key, value in dataset[0].items() if key in POLICY_INPUTS}
    for key in POLICY_INPUTS:
        assert evaluated[key].shape == trained[key].shape, key
        assert evaluated[key].dtype == trained[key].dtype, key
        torch.testing.assert_close(evaluated[key], trained[key], atol=1e-3, rtol=1e-5, msg=key)
    # LeRobot's own policies read the goal from the environment state.
    torch.testing.assert_close(evaluated[OBS_ENV_STATE], evaluated["observation.goal_param"])

    # And the policy, through its own preprocessor, acts the same on both.
    policy = make_policy(ParamSkillConfig(device="cpu"), ds_meta=dataset.meta)
    pre, _ = make_pre_post_processors(policy.config, dataset_stats=dataset.meta.stats)
    with torch.no_grad():
        actions = [policy.select_action(pre(dict(batch))) for batch in (evaluated, trained)]
    torch.testing.assert_close(actions[0], actions[1], atol=1e-4, rtol=1e-4)


CONFIGS = Path(__file__).parents[2] / "configs"


@pytest.mark.parametrize("preset", sorted(p.name for p in CONFIGS.glob("*.json")))
def test_config_presets_parse_as_lerobot_train_configs(preset, tmp_path):
    path = CONFIGS / preset
    config = draccus.parse(
        TrainPipelineConfig,
        config_path=str(path),
        args=[f"--dataset.repo_id={REPO_ID}", f"--output_dir={tmp_path / 'out'}"],
    )
    raw = json.loads(path.read_text())
    assert config.policy.type == raw["policy"]["type"] and config.env.type == raw["env"]["type"]
    assert config.batch_size == raw["batch_size"] and config.steps == raw["steps"]
    if config.policy.type == "paramskill":
        assert config.policy.use_goal == raw["policy"]["use_goal"]
        assert config.policy.optimizer_lr == raw["policy"]["optimizer_lr"]
    else:  # a peer: its declared inputs are what the env (and a --goal-env-state recording) provides
        from_env = env_to_policy_features(config.env)
        from_env[OBS_ENV_STATE] = from_env["observation.goal_param"]  # GoalAsEnvironmentStateStep
        for key, feature in config.policy.input_features.items():
            assert tuple(feature.shape) == tuple(from_env[key].shape), (preset, key)
        assert config.policy.pretrained_backbone_weights is None  # no ImageNet download offline


def test_config_presets_are_up_to_date():
    from configs.make_configs import HERE, all_presets

    for name, preset in all_presets().items():
        assert json.loads((HERE / name).read_text()) == preset, f"{name}: run python configs/make_configs.py"


def test_async_workers_answer_lerobots_attribute_checks():
    """lerobot-eval queries `task` and `task_description`; a missing attribute kills an async worker."""
    from lerobot.envs.utils import check_env_attributes_and_types

    envs = make_env(make_env_config("paramskill_button2d", goals="r2c1"), n_envs=2, use_async_envs=True)
    vec = envs["r2c1"][0]
    try:
        vec.reset(seed=[0, 1])
        check_env_attributes_and_types(vec)
        assert vec.get_attr("task") == ("r2c1", "r2c1")
        assert vec.call("task_description") == ("stop on the square at row 2, column 1",) * 2
        vec.step(np.zeros((2, 2), dtype=np.float32))  # the workers are still alive
    finally:
        vec.close()
