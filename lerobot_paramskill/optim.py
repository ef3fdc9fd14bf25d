"""NovoGrad as a LeRobot optimizer type (`--optimizer.type=novograd`), the paper's optimizer.

The implementation is `pytorch_optimizer.NovoGrad` (layer-wise second moment, updated every step); this
module only exposes it through LeRobot's `OptimizerConfig` registry so `lerobot-train` can build it and
save/load its state in checkpoints.
"""

from dataclasses import dataclass

import torch
from lerobot.optim import OptimizerConfig
from lerobot.optim.optimizers import OptimizerParams
from pytorch_optimizer import NovoGrad


@OptimizerConfig.register_subclass("novograd")
@dataclass
class NovoGradConfig(OptimizerConfig):
    """NovoGrad (Ginsburg et al., 2019).

    Args:
        lr: Learning rate (the paper: 5e-4).
        betas: Coefficients of the first moment and of the layer-wise second moment.
        eps: Added to the denominator.
        weight_decay: Weight decay coefficient.
        weight_decouple: Decoupled (AdamW-style) weight decay.
        grad_averaging: Multiply the normalised gradient by (1 - beta1) before the momentum update.
        grad_clip_norm: Gradient-norm clipping done by `lerobot-train` before the step (0 disables).
    """

    lr: float = 5e-4
    betas: tuple[float, float] = (0.95, 0.98)
    eps: float = 1e-8
    weight_decay: float = 0.0
    weight_decouple: bool = False
    grad_averaging: bool = False
    grad_clip_norm: float = 10.0

    def build(self, params: OptimizerParams) -> torch.optim.Optimizer:
        if isinstance(params, dict):
            params = list(params.values())
        optimizer = NovoGrad(
            params,
            lr=self.lr,
            betas=tuple(self.betas),
            eps=self.eps,
            weight_decay=self.weight_decay,
            weight_decouple=self.weight_decouple,
            grad_averaging=self.grad_averaging,
        )
        # pytorch_optimizer adds the per-group `step` counter lazily at the first step; LeRobot's resume
        # (`load_optimizer_state`) requires the fresh optimizer's param-group keys to match the saved ones.
        for group in optimizer.param_groups:
            group.setdefault("step", 0)
        return optimizer
