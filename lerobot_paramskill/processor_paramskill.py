"""Pre/post-processing pipelines of the ParamSkill policy (LeRobot's stock steps and step names).

Pre:  rename_observations_processor -> to_batch_processor -> device_processor -> normalizer_processor
Post: unnormalizer_processor -> device_processor (cpu)

Two ParamSkill specifics:

* The goal parameter tau is excluded from the normalizer (`normalize_observation_keys` lists every other
  input). The network maps tau to [-1, 1] from the goal space's bounds (`goal_low`/`goal_high`), never
  from the training subset's statistics, which would divide by ~0 on a dimension the subset keeps
  constant. The exclusion is part of the saved step config, so it survives `from_pretrained` and the
  `features`/`stats` overrides `lerobot-train` applies when fine-tuning.
* The auxiliary target (`aux_target_key`, e.g. `final_ee_pos`) is not an `observation.*` key, and
  LeRobot's `batch_to_transition` keeps only a fixed tuple of extra keys as complementary data, dropping
  the rest. `allow_batch_passthrough` adds the key to that tuple, so it rides through every pipeline
  (including ones rebuilt by `PolicyProcessorPipeline.from_pretrained`, whose converter is hard-wired)
  and lands back in the batch `forward` receives. The policy normalises it itself.
"""

from typing import Any

import torch
from lerobot.processor import (
    AddBatchDimensionProcessorStep,
    DeviceProcessorStep,
    NormalizerProcessorStep,
    PolicyAction,
    PolicyProcessorPipeline,
    RenameObservationsProcessorStep,
    UnnormalizerProcessorStep,
)
from lerobot.processor import converters as _converters
from lerobot.processor.factory import make_policy_processor_pipelines

from .configuration_paramskill import ParamSkillConfig


def allow_batch_passthrough(key: str) -> None:
    """Let a non-observation batch key survive LeRobot's batch -> transition -> batch conversion.

    LeRobot 0.6.1 keeps `_is_pad` keys and the keys listed in `converters._COMPLEMENTARY_KEYS` as
    complementary data; anything else is dropped before the first processor step. The tuple is read at
    call time, so extending it once per process is enough. Idempotent.
    """
    known = getattr(_converters, "_COMPLEMENTARY_KEYS", None)
    if known is None:
        raise RuntimeError(
            "This LeRobot version no longer has `lerobot.processor.converters._COMPLEMENTARY_KEYS`; "
            f"the ParamSkill auxiliary target {key!r} cannot be routed through the processor pipeline."
        )
    if key not in known:
        _converters._COMPLEMENTARY_KEYS = (*known, key)


def normalized_observation_keys(config: ParamSkillConfig) -> set[str]:
    """Every input feature except the goal parameter (normalised from the goal space in the model)."""
    return {key for key in (config.input_features or {}) if key != config.goal_key}


def make_paramskill_pre_post_processors(
    config: ParamSkillConfig,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """Build the ParamSkill pre- and post-processor pipelines.

    Args:
        config: The policy configuration (its input/output features must be set).
        dataset_stats: Dataset statistics for the normalizer (state and action); tau's entry is unused.

    Returns:
        The (preprocessor, postprocessor) pair, with LeRobot's default pipeline names.
    """
    allow_batch_passthrough(config.aux_target_key)
    features = {**config.input_features, **config.output_features}
    input_steps = [
        RenameObservationsProcessorStep(rename_map={}),
        AddBatchDimensionProcessorStep(),
        DeviceProcessorStep(device=config.device),
        NormalizerProcessorStep(
            features=features,
            norm_map=config.normalization_mapping,
            stats=dataset_stats,
            normalize_observation_keys=normalized_observation_keys(config),
        ),
    ]
    output_steps = [
        UnnormalizerProcessorStep(
            features=config.output_features, norm_map=config.normalization_mapping, stats=dataset_stats
        ),
        DeviceProcessorStep(device="cpu"),
    ]
    return make_policy_processor_pipelines(input_steps=input_steps, output_steps=output_steps)
