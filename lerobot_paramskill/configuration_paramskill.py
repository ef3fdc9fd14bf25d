"""Configuration of the deep parameterized skill policy (`--policy.type=paramskill`)."""

from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode, PreTrainedConfig
from lerobot.configs.types import FeatureType
from lerobot.optim import OptimizerConfig
from lerobot.optim.schedulers import CosineAnnealingWithWarmupSchedulerConfig, LRSchedulerConfig
from lerobot.utils.constants import ACTION, OBS_STATE

from .optim import NovoGradConfig

# Vision presets. "paper" is the authors' network at the paper's 160x120 input (for GPU users: ~50 samples/s
# on 2 CPU cores). "cpu" keeps its structure (own depth conv, 1x1 fuse, two 3x3 convs, 32 feature points)
# at 80x60 with narrower early layers and a stride-2 second conv: ~1600 samples/s on 2 cores (batch 64,
# forward + backward + NovoGrad; `benchmarks/bench_policy.py`). Every value can be overridden per field.
VISION_PRESETS: dict[str, dict] = {
    "cpu": {
        "image_size": [60, 80],
        "rgb_channels": 16,
        "depth_channels": 16,
        "first_kernel": 5,
        "first_stride": 2,
        "fuse_channels": 16,
        "conv_channels": [32, 32],
        "conv_kernels": [3, 3],
        "conv_strides": [2, 1],
    },
    "paper": {
        "image_size": [120, 160],
        "rgb_channels": 64,
        "depth_channels": 16,
        "first_kernel": 7,
        "first_stride": 2,
        "fuse_channels": 32,
        "conv_channels": [32, 32],
        "conv_kernels": [3, 3],
        "conv_strides": [1, 1],
    },
}

# Loss-weight presets from the paper, section III-D: (l1, l2, arccos, aux).
LOSS_PRESETS: dict[str, dict[str, float]] = {
    "buttons": {"l1_weight": 1.0, "l2_weight": 0.01, "arccos_weight": 0.005, "aux_weight": 1.0},
    "peg": {"l1_weight": 1.0, "l2_weight": 1.0, "arccos_weight": 10.0, "aux_weight": 1.0},
}

LR_SCHEDULES = ("constant", "cosine")


@PreTrainedConfig.register_subclass("paramskill")
@dataclass
class ParamSkillConfig(PreTrainedConfig):
    """Configuration of the deep parameterized skill policy (vision + auxiliary + control modules).

    The policy maps RGB (+ depth) images, the 5 most recent end-effector positions and a goal parameter
    tau to an end-effector linear velocity, and predicts the episode's final end-effector position as an
    auxiliary task whose prediction is fed into the control module.

    Fields left at `None` are filled in `__post_init__` from the selected preset (so `config.json` always
    holds the resolved values); any of them can be overridden from the command line, e.g.
    `--policy.vision_preset=paper --policy.image_size='[96,128]'`.

    Args:
        # Input / output structure.
        n_obs_steps: Must be 1 (the position history comes inside `observation.state`).
        rgb_key: Dataset/observation key of the RGB camera, (B, 3, H, W) float in [0, 1].
        depth_key: Key of the depth map, (B, 1, H, W) float32 in millimetres (LeRobot's decoded depth).
        goal_key: Key of the goal parameter tau, (B, k); any k (index 2, pixel 2, one-hot 9 or 16).
        aux_target_key: Training-only batch key of the auxiliary target (the episode's final EE position,
            (B, d), metres). It does not start with `observation.`, so it is never a policy input.
        normalization_mapping: VISUAL is IDENTITY (the network scales images itself). STATE and ACTION
            use MEAN_STD: positions and velocities are unbounded-ish continuous signals whose spread is
            well captured by the std, and a zero-mean/unit-scale target keeps the L1/L2 terms O(1).
            The goal parameter is never normalised by the processor (see `goal_low`/`goal_high`).

        # Goal conditioning.
        use_goal: False removes tau from every module (the paper's "ablated" baseline).
        aux_use_goal: Feed tau into the auxiliary module too (the paper found this generalises better).
        aux_goal_skip: Add a linear path from tau to the auxiliary prediction (beyond the paper). The final
            pose is an affine function of index or pixel tau on a fixed grid, so this path extrapolates to
            goals outside the training subset where the MLP alone only interpolates.
        control_relative_goal: Feed the control module goal-relative inputs instead of absolute ones (beyond
            the paper): the predicted final position minus the current one, and the position history
            relative to the current position (tau and absolute positions are left out). The expert's
            velocity depends on that offset alone, which a few training goals already cover in every
            direction, so the control module no longer has to extrapolate to unseen goals.
        image_goal_map: Predict the final pose from pixel tau through a learned image -> position map
            (beyond the paper). A softmax-weighted mean of the keypoints locates the end effector in the
            image, a linear map M takes it to the EE position, supervised at every frame by the newest
            position of `observation.state` (weight `locate_weight`), and the final pose is predicted as
            M(tau): pixel tau and the keypoints share the image's [-1, 1] frame. Every frame shows the end
            effector somewhere else, so M is determined by two training goals on one line, where a map fit
            to the goals alone is not. Replaces the auxiliary module (`aux_use_goal`, `aux_goal_skip`
            are then unused); needs a 2-number tau (`paramskill-record --goal-repr pixel`).
        control_sees_features: Feed the spatial-softmax features to the control module (the paper: True).
            False leaves vision to the final-pose prediction alone: the control module then sees no image,
            so at an unseen goal, where the end effector stops in a part of the image it never stopped in
            during training, its input looks like a training goal's.
        goal_low: Lower corner of the WHOLE goal space, one value per tau dimension.
        goal_high: Upper corner of the whole goal space. Tau is mapped linearly from [goal_low, goal_high]
            to [-1, 1] inside the network. When both are None they are read from the dataset metadata
            (`meta/info.json` -> `paramskill.goal_space.low/high`, written by `paramskill-record`) when the
            policy is built for training; they are then stored in `config.json`. Never derived from the
            training subset's statistics: a tau dimension that is constant on the subset would explode
            on unseen goals.

        # Vision module.
        vision_preset: "cpu" (small input, narrow layers) or "paper" (the authors' network at 160x120).
        use_depth: Use the depth camera (own first conv, concatenated with the RGB one). False for users
            without a depth camera.
        depth_range_mm: [near, far] in millimetres mapped to [-1, 1]; depth outside is clamped.
        image_size: [H, W] the network sees; inputs of another size are resized inside the model.
        rgb_channels: Output channels of the first RGB conv (paper 64).
        depth_channels: Output channels of the first depth conv (paper 16).
        first_kernel: Kernel of both first convs (paper 7).
        first_stride: Stride of both first convs (paper 2).
        fuse_channels: Output channels of the 1x1 conv fusing RGB and depth features (paper 32; 0 drops
            the 1x1 conv and the next conv mixes the concatenated features directly).
        conv_channels: Output channels of the following convs (paper [32, 32]); the last one is the number
            of spatial-softmax feature points (2 numbers each).
        conv_kernels: Kernel of each following conv (paper [3, 3]).
        conv_strides: Stride of each following conv (paper [1, 1]).
        softmax_temperature: Initial temperature of the spatial softmax.
        learnable_temperature: Learn the temperature (log-parameterised) or keep it fixed.

        # Auxiliary and control modules.
        aux_hidden_dim: Width of the auxiliary module's hidden layer (paper 40).
        control_hidden_dims: Widths of the control module's hidden layers (paper width 50).
        output_init_std: Std of the normal init of both output layers' weights (biases zero); small, as
            the authors did.

        # Loss.
        loss_preset: "buttons" (1.0, 0.01, 0.005, 1.0) or "peg" (1.0, 1.0, 10.0, 1.0).
        l1_weight: Weight of the L1 action loss (sum over action dims, mean over the batch).
        l2_weight: Weight of the squared-L2 action loss.
        arccos_weight: Weight of the angle between predicted and target velocity (radians).
        aux_weight: Weight of the squared-L2 auxiliary loss.
        locate_weight: Weight of the squared-L2 end-effector localisation loss of `image_goal_map`.
        arccos_min_speed: Target speeds below this (m/s, physical units) have no direction and are
            masked out of the arccos term; also the floor of both norms in the cosine.
        arccos_eps: The cosine is clamped to [-1 + eps, 1 - eps] so arccos has finite gradients.

        # Training preset (the batch size is a train-config field: the paper used `--batch_size=64`).
        optimizer_lr: NovoGrad learning rate (paper 5e-4).
        optimizer_betas: NovoGrad betas.
        optimizer_weight_decay: NovoGrad weight decay.
        optimizer_grad_clip_norm: Gradient clipping applied by `lerobot-train` before the step.
        lr_schedule: "constant" (the paper) or "cosine": a linear warmup over `lr_warmup_steps`, then a
            cosine decay to zero at the run's last step (LeRobot's `cosine_annealing_with_warmup`). The
            decay lets a short run at a high peak LR still settle precisely on the goals.
        lr_warmup_steps: Warmup steps of the cosine schedule.
    """

    # Input / output structure.
    n_obs_steps: int = 1
    rgb_key: str = "observation.images.rgb"
    depth_key: str = "observation.images.depth"
    goal_key: str = "observation.goal_param"
    aux_target_key: str = "final_ee_pos"

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "VISUAL": NormalizationMode.IDENTITY,
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    # Goal conditioning.
    use_goal: bool = True
    aux_use_goal: bool = True
    aux_goal_skip: bool = False
    control_relative_goal: bool = False
    image_goal_map: bool = False
    control_sees_features: bool = True
    goal_low: list[float] | None = None
    goal_high: list[float] | None = None

    # Vision module.
    vision_preset: str = "cpu"
    use_depth: bool = True
    depth_range_mm: list[float] = field(default_factory=lambda: [0.0, 2000.0])
    image_size: list[int] | None = None
    rgb_channels: int | None = None
    depth_channels: int | None = None
    first_kernel: int | None = None
    first_stride: int | None = None
    fuse_channels: int | None = None
    conv_channels: list[int] | None = None
    conv_kernels: list[int] | None = None
    conv_strides: list[int] | None = None
    softmax_temperature: float = 1.0
    learnable_temperature: bool = True

    # Auxiliary and control modules.
    aux_hidden_dim: int = 40
    control_hidden_dims: list[int] = field(default_factory=lambda: [50, 50])
    output_init_std: float = 1e-3

    # Loss.
    loss_preset: str = "buttons"
    l1_weight: float | None = None
    l2_weight: float | None = None
    arccos_weight: float | None = None
    aux_weight: float | None = None
    locate_weight: float = 1.0
    arccos_min_speed: float = 1e-3
    arccos_eps: float = 1e-6

    # Training preset.
    optimizer_lr: float = 5e-4
    optimizer_betas: tuple[float, float] = (0.95, 0.98)
    optimizer_weight_decay: float = 0.0
    optimizer_grad_clip_norm: float = 10.0
    lr_schedule: str = "constant"
    lr_warmup_steps: int = 50

    def __post_init__(self):
        super().__post_init__()

        if self.n_obs_steps != 1:
            raise ValueError(
                f"`n_obs_steps` must be 1 (the position history is part of `observation.state`), "
                f"got {self.n_obs_steps}."
            )
        if self.vision_preset not in VISION_PRESETS:
            raise ValueError(
                f"`vision_preset` must be one of {sorted(VISION_PRESETS)}, got {self.vision_preset!r}."
            )
        for name, value in VISION_PRESETS[self.vision_preset].items():
            if getattr(self, name) is None:
                setattr(self, name, list(value) if isinstance(value, list) else value)
        if self.image_goal_map and not self.use_goal:
            raise ValueError("`image_goal_map` maps tau to a position: keep --policy.use_goal=true.")
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"`lr_schedule` must be one of {list(LR_SCHEDULES)}, got {self.lr_schedule!r}.")
        if self.loss_preset not in LOSS_PRESETS:
            raise ValueError(
                f"`loss_preset` must be one of {sorted(LOSS_PRESETS)}, got {self.loss_preset!r}."
            )
        for name, value in LOSS_PRESETS[self.loss_preset].items():
            if getattr(self, name) is None:
                setattr(self, name, value)

        if len(self.image_size) != 2 or min(self.image_size) < 1:
            raise ValueError(f"`image_size` must be [H, W] with positive entries, got {self.image_size}.")
        if self.fuse_channels < 0:
            raise ValueError(f"`fuse_channels` must be >= 0 (0: no 1x1 conv), got {self.fuse_channels}.")
        for name in ("rgb_channels", "first_kernel", "first_stride", "aux_hidden_dim"):
            if getattr(self, name) < 1:
                raise ValueError(f"`{name}` must be >= 1, got {getattr(self, name)}.")
        if self.use_depth and self.depth_channels < 1:
            raise ValueError(f"`depth_channels` must be >= 1 when `use_depth`, got {self.depth_channels}.")
        if not self.conv_channels:
            raise ValueError("`conv_channels` must list at least one conv layer.")
        for name in ("conv_kernels", "conv_strides"):
            if len(getattr(self, name)) != len(self.conv_channels):
                raise ValueError(
                    f"`{name}` must have one entry per `conv_channels` entry "
                    f"({len(self.conv_channels)}), got {getattr(self, name)}."
                )
        if min(self.conv_channels + self.conv_kernels + self.conv_strides) < 1:
            raise ValueError("`conv_channels`, `conv_kernels` and `conv_strides` must be >= 1.")
        if any(w < 1 for w in self.control_hidden_dims):
            raise ValueError(f"`control_hidden_dims` must be positive, got {self.control_hidden_dims}.")
        if len(self.depth_range_mm) != 2 or not self.depth_range_mm[1] > self.depth_range_mm[0]:
            raise ValueError(
                f"`depth_range_mm` must be [near, far] with far > near, got {self.depth_range_mm}."
            )
        if self.softmax_temperature <= 0:
            raise ValueError(f"`softmax_temperature` must be > 0, got {self.softmax_temperature}.")
        for name in (
            "l1_weight",
            "l2_weight",
            "arccos_weight",
            "aux_weight",
            "locate_weight",
            "arccos_min_speed",
        ):
            if getattr(self, name) < 0:
                raise ValueError(f"`{name}` must be >= 0, got {getattr(self, name)}.")
        if not 0 < self.arccos_eps < 0.5:
            raise ValueError(f"`arccos_eps` must be in (0, 0.5), got {self.arccos_eps}.")
        if (self.goal_low is None) != (self.goal_high is None):
            raise ValueError("`goal_low` and `goal_high` must be given together (or both left unset).")
        if self.goal_low is not None:
            self.goal_low = [float(v) for v in self.goal_low]
            self.goal_high = [float(v) for v in self.goal_high]
            if len(self.goal_low) != len(self.goal_high):
                raise ValueError(
                    f"`goal_low` and `goal_high` must have the same length, got {len(self.goal_low)} "
                    f"and {len(self.goal_high)}."
                )
            if any(h < lo for lo, h in zip(self.goal_low, self.goal_high, strict=True)):
                raise ValueError(
                    f"`goal_high` must be >= `goal_low`, got {self.goal_low} / {self.goal_high}."
                )

    # ----------------------------------------------------------------------------------------------------
    # LeRobot interface.

    def get_optimizer_preset(self) -> OptimizerConfig:
        return NovoGradConfig(
            lr=self.optimizer_lr,
            betas=tuple(self.optimizer_betas),
            weight_decay=self.optimizer_weight_decay,
            grad_clip_norm=self.optimizer_grad_clip_norm,
        )

    def get_scheduler_preset(self) -> LRSchedulerConfig | None:
        if self.lr_schedule == "cosine":
            return CosineAnnealingWithWarmupSchedulerConfig(num_warmup_steps=self.lr_warmup_steps)
        return None

    def validate_features(self) -> None:
        inputs = self.input_features or {}
        rgb = inputs.get(self.rgb_key)
        if rgb is None or rgb.type is not FeatureType.VISUAL or rgb.shape[0] != 3:
            raise ValueError(
                f"ParamSkill needs a 3-channel image feature at `rgb_key`={self.rgb_key!r}; "
                f"input features are {sorted(inputs)}."
            )
        if self.use_depth:
            depth = inputs.get(self.depth_key)
            if depth is None or depth.type is not FeatureType.VISUAL or depth.shape[0] != 1:
                raise ValueError(
                    f"`use_depth` is set but there is no 1-channel depth feature at `depth_key`="
                    f"{self.depth_key!r} (input features {sorted(inputs)}); pass --policy.use_depth=false "
                    f"to train without depth."
                )
        if OBS_STATE not in inputs:
            raise ValueError(f"ParamSkill needs `{OBS_STATE}` (the EE position history) among the inputs.")
        if self.use_goal:
            if self.goal_key not in inputs:
                raise ValueError(
                    f"`use_goal` is set but `goal_key`={self.goal_key!r} is not an input feature "
                    f"({sorted(inputs)}); pass --policy.use_goal=false for the ablated baseline."
                )
            if self.goal_low is not None and len(self.goal_low) != self.goal_dim:
                raise ValueError(
                    f"`goal_low`/`goal_high` have {len(self.goal_low)} entries but tau has {self.goal_dim}."
                )
        if self.image_goal_map and self.goal_dim != 2:
            raise ValueError(
                f"`image_goal_map` reads tau as a position in the image, so tau must be a pixel position "
                f"(2 numbers, `paramskill-record --goal-repr pixel`); this one has {self.goal_dim}."
            )
        if self.action_feature is None or len(self.action_feature.shape) != 1:
            raise ValueError(f"ParamSkill needs a 1-D `{ACTION}` output feature (the EE velocity).")
        if self.state_dim % self.action_dim != 0:
            raise ValueError(
                f"`{OBS_STATE}` ({self.state_dim} numbers) must hold whole EE positions of the action's "
                f"dimension ({self.action_dim}). Are the policy and the dataset/env from the same "
                "environment? (button2d: 2-d actions and 10-number states; button and peg: 3 and 15)"
            )

    @property
    def action_dim(self) -> int:
        return self.action_feature.shape[0]

    @property
    def state_dim(self) -> int:
        return self.input_features[OBS_STATE].shape[0]

    @property
    def goal_dim(self) -> int:
        return self.input_features[self.goal_key].shape[0] if self.use_goal else 0

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> None:
        # None, not [0]: the batch's `action` is already the current frame's velocity, and in LeRobot 0.6.1
        # any delta index makes the dataset re-read (and re-decode the images of) every queried row,
        # which more than doubles the data-loading time per frame on image datasets.
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None
