"""FlowNet's multi-scale training loss (Dosovitskiy et al. 2015; NVIDIA's ``MultiScale``): the
end-point error of every decoder output against the ground truth average-pooled to its scale,
weighted 0.32 / 2^i from the finest (1/4) to the coarsest (1/64) output, in units of flow / 20.
Invalid pixels (out of view, occluded) are left out of every pool and every mean."""

import torch
import torch.nn.functional as F

DIV_FLOW = 20.0
SCALE_WEIGHTS = (0.32, 0.16, 0.08, 0.04, 0.02)  # flow2 .. flow6 (NVIDIA: l_weight 0.32 / 2**scale)


def pooled_target(flow: torch.Tensor, valid: torch.Tensor, factor: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The mean of the valid flows in each ``factor`` x ``factor`` block, and where any is valid."""
    v = valid.unsqueeze(1).to(flow.dtype)
    total = F.avg_pool2d(flow * v, factor)
    share = F.avg_pool2d(v, factor)
    return total / share.clamp_min(1e-12), share[:, 0] > 0


def multiscale_epe_loss(predictions, flow: torch.Tensor, valid: torch.Tensor, weights=SCALE_WEIGHTS) -> torch.Tensor:
    """``predictions``: (flow2, ..., flow6) of a FlowNet in flow / 20 at 1/4 .. 1/64 of the input;
    ``flow`` (B, 2, H, W) in pixels, ``valid`` (B, H, W). The weighted sum of mean masked EPEs."""
    loss = flow.new_zeros(())
    for i, (pred, w) in enumerate(zip(predictions, weights)):
        target, mask = pooled_target(flow / DIV_FLOW, valid, 4 * 2**i)
        if target.shape[-2:] != pred.shape[-2:]:
            raise ValueError(f"decoder output {i} is {tuple(pred.shape[-2:])}, the ground truth pools to {tuple(target.shape[-2:])}")
        epe = torch.linalg.vector_norm(pred - target, dim=1)
        m = mask.to(epe.dtype)
        loss = loss + w * (epe * m).sum() / m.sum().clamp_min(1.0)
    return loss
