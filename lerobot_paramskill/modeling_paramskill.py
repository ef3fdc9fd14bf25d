"""Deep parameterized skills (the paper's section III) as a LeRobot policy.

`ParamSkillNet` is a bare `nn.Module` mapping tensors to tensors (images, position history, tau ->
velocity, auxiliary final-position prediction). `ParamSkillPolicy` wraps it for LeRobot: it resolves the
goal space, assembles the loss and implements `select_action`.
"""

import math
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from lerobot.configs import NormalizationMode
from lerobot.policies.pretrained import PreTrainedPolicy
from lerobot.utils.constants import ACTION, OBS_STATE
from torch import Tensor, nn

from .configuration_paramskill import ParamSkillConfig
from .processor_paramskill import allow_batch_passthrough

# ------------------------------------------------------------------------------------------------------
# Network.


class SpatialSoftmax(nn.Module):
    """Per-channel softmax over the image plane, returning each channel's expected (x, y) position.

    Coordinates are in [-1, 1]: x runs along the width (column index, left -> right) and y along the
    height (row index, top -> bottom). Output layout: (B, 2 * C) as [x_0, y_0, x_1, y_1, ...].
    """

    def __init__(self, height: int, width: int, temperature: float = 1.0, learnable: bool = True):
        super().__init__()
        ys = torch.linspace(-1.0, 1.0, height) if height > 1 else torch.zeros(1)
        xs = torch.linspace(-1.0, 1.0, width) if width > 1 else torch.zeros(1)
        grid_y, grid_x = torch.meshgrid(ys, xs, indexing="ij")  # (H, W) each: row -> y, column -> x
        self.register_buffer("grid", torch.stack([grid_x.reshape(-1), grid_y.reshape(-1)], dim=-1), False)
        log_t = torch.tensor(math.log(temperature))
        if learnable:
            self.log_temperature = nn.Parameter(log_t)
        else:
            self.register_buffer("log_temperature", log_t)

    def forward(self, features: Tensor) -> Tensor:
        b, c, h, w = features.shape
        logits = features.reshape(b, c, h * w) / self.log_temperature.exp()
        attention = torch.softmax(logits, dim=-1)
        return (attention @ self.grid).reshape(b, 2 * c)  # (B, C, HW) @ (HW, 2)


def _mlp(in_dim: int, hidden: list[int], out_dim: int, init_std: float) -> nn.Sequential:
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_dim, width), nn.ReLU()]
        in_dim = width
    out = nn.Linear(in_dim, out_dim)
    nn.init.normal_(out.weight, std=init_std)
    nn.init.zeros_(out.bias)
    layers.append(out)
    return nn.Sequential(*layers)


class ParamSkillNet(nn.Module):
    """Vision (conv + spatial softmax), auxiliary and control modules.

    Inputs: rgb (B, 3, H, W) in [0, 1]; depth (B, 1, H, W) in millimetres or None; state (B, S) the
    normalised position history; goal (B, k) raw tau or None. Outputs: (velocity (B, d), aux (B, d),
    located (B, d) or None), in the normalised spaces of action and EE position; `located` is the EE
    position read from the image (`image_goal_map` only).
    """

    def __init__(self, config: ParamSkillConfig, state_dim: int, action_dim: int, goal_dim: int):
        super().__init__()
        self.config = config
        self.use_depth = config.use_depth
        self.use_goal = config.use_goal and goal_dim > 0
        self.image_size = tuple(config.image_size)
        pad = config.first_kernel // 2
        self.rgb_conv = nn.Conv2d(3, config.rgb_channels, config.first_kernel, config.first_stride, pad)
        first_out = config.rgb_channels
        if self.use_depth:
            self.depth_conv = nn.Conv2d(
                1, config.depth_channels, config.first_kernel, config.first_stride, pad
            )
            first_out += config.depth_channels
        layers: list[nn.Module] = []
        in_ch = first_out
        if config.fuse_channels > 0:  # 1x1 conv mixing the RGB and depth features
            layers += [nn.Conv2d(first_out, config.fuse_channels, 1), nn.ReLU()]
            in_ch = config.fuse_channels
        for ch, k, s in zip(config.conv_channels, config.conv_kernels, config.conv_strides, strict=True):
            layers += [nn.Conv2d(in_ch, ch, k, s, k // 2), nn.ReLU()]
            in_ch = ch
        self.trunk = nn.Sequential(*layers)
        with torch.no_grad():
            probe_depth = torch.zeros(1, 1, *self.image_size) if self.use_depth else None
            fh, fw = self._conv_features(torch.zeros(1, 3, *self.image_size), probe_depth).shape[-2:]
        self.spatial_softmax = SpatialSoftmax(
            fh, fw, config.softmax_temperature, config.learnable_temperature
        )
        n_points = 2 * in_ch

        if self.use_goal:
            low = torch.tensor(config.goal_low, dtype=torch.float32)
            high = torch.tensor(config.goal_high, dtype=torch.float32)
            span = high - low
            # A degenerate goal-space dimension (low == high) carries no information: only centre it.
            self.register_buffer("goal_center", (low + high) / 2, persistent=False)
            half_span = torch.where(span > 0, span / 2, torch.ones_like(span))
            self.register_buffer("goal_half_span", half_span, persistent=False)
        aux_goal_dim = goal_dim if (self.use_goal and config.aux_use_goal) else 0
        ctrl_goal_dim = goal_dim if self.use_goal else 0
        self.image_goal_map = self.use_goal and config.image_goal_map
        self.aux, self.aux_goal_skip = None, None
        if self.image_goal_map:
            # Which keypoints follow the end effector (uniform at first), and the image -> position map.
            self.ee_keypoint_logits = nn.Parameter(torch.zeros(in_ch))
            self.image_to_position = nn.Linear(2, action_dim)
        else:
            self.aux = _mlp(
                n_points + aux_goal_dim, [config.aux_hidden_dim], action_dim, config.output_init_std
            )
            if self.use_goal and config.aux_goal_skip:
                self.aux_goal_skip = nn.Linear(goal_dim, action_dim)
        self.control_relative_goal = config.control_relative_goal
        self.control_sees_features = config.control_sees_features
        if self.control_relative_goal:  # offset to the predicted target + history relative to now
            control_dim = action_dim + (state_dim - action_dim)
        else:  # the paper: features, position history, tau, predicted final pose
            control_dim = state_dim + ctrl_goal_dim + action_dim
        if self.control_sees_features:
            control_dim += n_points
        self.control = _mlp(
            control_dim,
            list(config.control_hidden_dims),
            action_dim,
            config.output_init_std,
        )
        self.aux_use_goal = aux_goal_dim > 0

    def normalize_goal(self, goal: Tensor) -> Tensor:
        """Map tau linearly from the goal space [goal_low, goal_high] to [-1, 1]."""
        return (goal - self.goal_center) / self.goal_half_span

    def _resize(self, image: Tensor) -> Tensor:
        h, w = image.shape[-2:]
        th, tw = self.image_size
        if (h, w) == (th, tw):
            return image
        if (h, w) == (2 * th, 2 * tw):
            # Bilinear at exactly half size averages each 2x2 block (an exact box filter), and is ~4x
            # faster on the CPU than avg_pool2d / "area".
            return F.interpolate(image, size=self.image_size, mode="bilinear", align_corners=False)
        downsampling = h > th or w > tw
        return F.interpolate(image, size=self.image_size, mode="bilinear", antialias=downsampling)

    def _conv_features(self, rgb: Tensor, depth: Tensor | None) -> Tensor:
        x = F.relu(self.rgb_conv(rgb))
        if self.use_depth:
            x = torch.cat([x, F.relu(self.depth_conv(depth))], dim=1)
        return self.trunk(x)

    def scale_images(self, rgb: Tensor, depth: Tensor | None) -> tuple[Tensor, Tensor | None]:
        """Resize to `image_size` and scale RGB and depth to [-1, 1]."""
        if rgb.dtype == torch.uint8:
            rgb = rgb.float() / 255.0
        rgb = self._resize(rgb) * 2.0 - 1.0
        if self.use_depth:
            near, far = self.config.depth_range_mm
            depth = self._resize(depth.float())
            depth = torch.nan_to_num(depth, nan=far, posinf=far, neginf=near).clamp(near, far)
            depth = (depth - near) * (2.0 / (far - near)) - 1.0
        return rgb, depth

    def forward(
        self, rgb: Tensor, depth: Tensor | None, state: Tensor, goal: Tensor | None
    ) -> tuple[Tensor, Tensor, Tensor | None]:
        rgb, depth = self.scale_images(rgb, depth)
        points = self.spatial_softmax(self._conv_features(rgb, depth))
        tau = self.normalize_goal(goal) if self.use_goal else None
        located = None
        if self.image_goal_map:
            weights = torch.softmax(self.ee_keypoint_logits, dim=0).unsqueeze(-1)
            ee_in_image = (points.unflatten(-1, (-1, 2)) * weights).sum(1)  # (B, 2), the image's frame
            located = self.image_to_position(ee_in_image)
            aux = self.image_to_position(tau)
        else:
            aux = self.aux(torch.cat([points, tau], dim=-1) if self.aux_use_goal else points)
            if self.aux_goal_skip is not None:
                aux = aux + self.aux_goal_skip(tau)
        if self.control_relative_goal:
            # aux and the positions of the history share one normalised frame; the newest comes first.
            d = aux.shape[-1]
            current = state[:, :d]
            past = (state[:, d:].unflatten(-1, (-1, d)) - current.unsqueeze(1)).flatten(1)
            control_in = [aux - current, past]
        else:
            control_in = [state] + ([tau] if self.use_goal else []) + [aux]
        if self.control_sees_features:
            control_in.insert(0, points)
        velocity = self.control(torch.cat(control_in, dim=-1))
        return velocity, aux, located


# ------------------------------------------------------------------------------------------------------
# Goal space.


def goal_space_from_dataset_meta(dataset_meta: Any, goal_key: str) -> tuple[list[float], list[float]] | None:
    """The goal space's bounds recorded by `paramskill-record`, or None.

    They live in the goal feature's own `info` dict (`features[goal_key]["info"]["paramskill"]`): LeRobot
    keeps a feature's `info` but drops unknown top-level keys of `meta/info.json` when it rewrites it.
    """
    feature = (getattr(dataset_meta, "features", None) or {}).get(goal_key) or {}
    recording = (feature.get("info") or {}).get("paramskill") or {}
    if "goal_space_low" not in recording or "goal_space_high" not in recording:
        return None
    return [float(v) for v in recording["goal_space_low"]], [float(v) for v in recording["goal_space_high"]]


def _affine_from_stats(stats: dict | None, mode: NormalizationMode, dim: int) -> tuple[Tensor, Tensor]:
    """(scale, offset) with physical = normalised * scale + offset, matching LeRobot's normalizer."""
    one, zero = torch.ones(dim), torch.zeros(dim)
    if not stats:
        return one, zero

    def _get(name: str) -> Tensor | None:
        value = stats.get(name)
        if value is None:
            return None
        value = value.detach().cpu() if isinstance(value, Tensor) else torch.as_tensor(np.asarray(value))
        return value.float().reshape(-1)[:dim]

    if mode is NormalizationMode.MEAN_STD and (mean := _get("mean")) is not None:
        return _get("std"), mean
    if mode is NormalizationMode.MIN_MAX and (lo := _get("min")) is not None:
        hi = _get("max")
        return (hi - lo) / 2, (hi + lo) / 2
    if mode in (NormalizationMode.QUANTILES, NormalizationMode.QUANTILE10):
        lo_name, hi_name = ("q01", "q99") if mode is NormalizationMode.QUANTILES else ("q10", "q90")
        if (lo := _get(lo_name)) is not None:
            hi = _get(hi_name)
            return (hi - lo) / 2, (hi + lo) / 2
    return one, zero


# ------------------------------------------------------------------------------------------------------
# Policy.


class ParamSkillPolicy(PreTrainedPolicy):
    """Goal-parameterised visuomotor policy pi(u_t | o_t, tau) trained by behaviour cloning."""

    config_class = ParamSkillConfig
    name = "paramskill"

    def __init__(
        self,
        config: ParamSkillConfig,
        dataset_stats: dict[str, dict[str, Any]] | None = None,
        dataset_meta: Any | None = None,
        **kwargs,
    ):
        """
        Args:
            config: The policy configuration (input/output features set, e.g. by `make_policy`).
            dataset_stats: Dataset statistics; used for the action and EE-position scales of the loss.
            dataset_meta: Dataset metadata; the goal space is read from it when the config has none.
        """
        super().__init__(config)
        if config.use_goal and config.goal_low is None:
            bounds = goal_space_from_dataset_meta(dataset_meta, config.goal_key) if dataset_meta else None
            if bounds is None:
                raise ValueError(
                    "ParamSkill normalises tau from the whole goal space, which was not found: the dataset "
                    "metadata has no goal space recorded by paramskill-record. Pass the bounds, e.g. "
                    "--policy.goal_low='[0,0]' --policy.goal_high='[2,2]' (or --policy.use_goal=false)."
                )
            config.goal_low, config.goal_high = bounds
        config.validate_features()
        allow_batch_passthrough(config.aux_target_key)
        self.config = config
        d = config.action_dim
        self.model = ParamSkillNet(config, config.state_dim, d, config.goal_dim)

        # Affine maps between normalised and physical units, used only by the loss: the arccos term is
        # computed on physical velocities (a per-dimension mean/std shift would change directions and move
        # "at rest" away from 0), and the auxiliary target is expressed in the same normalised frame as
        # the newest position of `observation.state` (the same physical quantity), so its prediction, fed
        # to the control module, lives in the frame of the position inputs. Saved with the weights.
        stats = dataset_stats or {}
        norm = config.normalization_mapping
        a_scale, a_offset = _affine_from_stats(stats.get(ACTION), NormalizationMode(norm["ACTION"]), d)
        p_scale, p_offset = _affine_from_stats(stats.get(OBS_STATE), NormalizationMode(norm["STATE"]), d)
        self.register_buffer("action_scale", a_scale.clone())
        self.register_buffer("action_offset", a_offset.clone())
        self.register_buffer("position_scale", p_scale.clone())
        self.register_buffer("position_offset", p_offset.clone())
        self.reset()

    def get_optim_params(self):
        return self.parameters()

    def reset(self):
        """Nothing to reset: the policy acts on the current observation (history is in the state)."""

    def _run(self, batch: dict[str, Tensor]) -> tuple[Tensor, Tensor, Tensor | None]:
        cfg = self.config
        depth = batch[cfg.depth_key] if cfg.use_depth else None
        goal = batch[cfg.goal_key] if self.model.use_goal else None
        state = batch[OBS_STATE]
        if goal is not None and goal.ndim == state.ndim - 1:
            # LeRobot's to_batch_processor batches only state and image keys of a single observation.
            goal = goal.unsqueeze(0)
        return self.model(batch[cfg.rgb_key], depth, state, goal)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, 1, d) normalised velocity: a chunk of one step."""
        self.eval()
        return self._run(batch)[0].unsqueeze(1)

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        """(B, d) normalised velocity for the current observation (the postprocessor unnormalises it)."""
        self.eval()
        return self._run(batch)[0]

    def forward(self, batch: dict[str, Tensor], reduction: str = "mean") -> tuple[Tensor, dict]:
        """Behaviour-cloning loss: l1 * L1 + l2 * L2 + acos * arccos + aux * L2(aux).

        L1/L2 act on normalised velocities (every dimension O(1), so the preset weights transfer between
        environments with different speeds); the arccos term on physical ones (see `__init__`).
        """
        cfg = self.config
        if cfg.aux_target_key not in batch:
            raise KeyError(
                f"The auxiliary target `{cfg.aux_target_key}` is missing from the training batch (keys: "
                f"{sorted(batch)}); the dataset must contain it (set --policy.aux_target_key)."
            )
        pred, aux_pred, located = self._run(batch)
        pred, aux_pred = pred.float(), aux_pred.float()
        target = batch[ACTION].float()
        if target.ndim == 3:  # (B, 1, d) when the dataset applies action_delta_indices=[0]
            target = target[:, 0]
        aux_phys = batch[cfg.aux_target_key].to(pred.device).float()
        aux_target = (aux_phys - self.position_offset) / (self.position_scale + 1e-8)

        l1 = (pred - target).abs().sum(-1)
        l2 = (pred - target).pow(2).sum(-1)
        aux = (aux_pred - aux_target).pow(2).sum(-1)
        arccos, valid = self._arccos(
            pred * self.action_scale + self.action_offset, target * self.action_scale + self.action_offset
        )
        per_sample = (
            cfg.l1_weight * l1 + cfg.l2_weight * l2 + cfg.arccos_weight * arccos + cfg.aux_weight * aux
        )
        n_valid = valid.sum().clamp_min(1)
        info = {
            "l1_loss": l1.mean().item(),
            "l2_loss": l2.mean().item(),
            "arccos_loss": (arccos.sum() / n_valid).item(),
            "aux_loss": aux.mean().item(),
            "arccos_valid_frac": valid.float().mean().item(),
        }
        locate = torch.zeros_like(l1)
        if located is not None:  # the newest position of the (normalised) state: where the EE is now
            locate = (located.float() - batch[OBS_STATE][:, : self.config.action_dim].float()).pow(2).sum(-1)
            per_sample = per_sample + cfg.locate_weight * locate
            info["locate_loss"] = locate.mean().item()
        if reduction == "none":
            return per_sample, info
        # The arccos term is averaged over the samples where it is defined (moving targets).
        loss = (
            cfg.l1_weight * l1.mean()
            + cfg.l2_weight * l2.mean()
            + cfg.arccos_weight * arccos.sum() / n_valid
            + cfg.aux_weight * aux.mean()
            + cfg.locate_weight * locate.mean()
        )
        return loss, info

    def _arccos(self, pred: Tensor, target: Tensor) -> tuple[Tensor, Tensor]:
        """Angle between predicted and target velocities, 0 where the target is (nearly) at rest.

        Finite with finite gradients for zero targets (masked) and zero predictions (norm floor), and
        away from |cos| = 1 where d arccos / d cos is infinite (clamp).
        """
        cfg = self.config
        floor = max(cfg.arccos_min_speed, 1e-12)
        t_norm = target.norm(dim=-1)
        valid = t_norm >= cfg.arccos_min_speed
        # Masked samples get a harmless unit target so nothing on their path is 0/0.
        safe_target = torch.where(valid.unsqueeze(-1), target, torch.ones_like(target))
        p_norm = pred.pow(2).sum(-1).add(floor**2).sqrt()
        cos = (pred * safe_target).sum(-1) / (p_norm * safe_target.norm(dim=-1).clamp_min(floor))
        angle = torch.acos(cos.clamp(-1 + cfg.arccos_eps, 1 - cfg.arccos_eps))
        return torch.where(valid, angle, torch.zeros_like(angle)), valid
