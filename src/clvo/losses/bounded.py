"""Bounded pose regression loss, paper Eq. 3-6, vectorised over batch, time and window.

L(p) = delta |t_hat - t|^2 + zeta |r_hat - r|^2 on pose 6-vectors (Eq. 6). L_rel is L of every
relative pose T_{t-1,t} (Eq. 4). L_com is L of the windowed composite T_{t-w,t} of the
predictions against the ground truth's (Eq. 10 via ``clvo.geometry``), counted at t only where it
grew from t-1 (Eq. 5; the comparison is made without gradient, and the first composite, t = w,
has no predecessor and always counts). L_total = sum_t alpha L_rel + (1 - alpha) L_com (Eq. 3),
averaged over the batch.
"""

from dataclasses import dataclass

import torch

from ..geometry import windowed_composite_poses
from ..geometry.checks import check_tensor


def pose_error(pred: torch.Tensor, target: torch.Tensor, delta: float, zeta: float) -> torch.Tensor:
    """Eq. 6 on (..., 6) pose vectors -> (...)."""
    d = pred - target
    return delta * d[..., :3].square().sum(-1) + zeta * d[..., 3:].square().sum(-1)


@dataclass
class LossTerms:
    total: torch.Tensor  # scalar, averaged over the batch
    rel: torch.Tensor  # scalar: sum_t L_rel, batch mean
    com: torch.Tensor  # scalar: sum_t masked L_com, batch mean
    com_mask: torch.Tensor  # (B, T - w + 1) bool: which composites counted


def bounded_pose_loss_terms(pred: torch.Tensor, target: torch.Tensor, alpha: float, window: int, delta: float = 1.0, zeta: float = 100.0,
                            rotation: str = "euler") -> LossTerms:
    """The loss and its terms for relative 6-vectors ``pred`` and ``target`` of shape (B, T, 6)."""
    check_tensor(pred, "pred", (None, 6), leading=1)
    check_tensor(target, "target", (None, 6), leading=1)
    if pred.shape != target.shape:
        raise ValueError(f"pred and target must both be (B, T, 6) of one shape, got {tuple(pred.shape)} and {tuple(target.shape)}")
    rel = pose_error(pred, target, delta, zeta).sum(1)
    B, T, _ = pred.shape
    if alpha >= 1.0 or window > T:
        com_mask = torch.zeros(B, max(T - window + 1, 0), dtype=torch.bool, device=pred.device)
        com = torch.zeros(B, dtype=pred.dtype, device=pred.device)
    else:
        l_com = pose_error(windowed_composite_poses(pred, window, rotation), windowed_composite_poses(target, window, rotation), delta, zeta)
        with torch.no_grad():
            grew = torch.ones_like(l_com, dtype=torch.bool)
            grew[:, 1:] = l_com[:, 1:] > l_com[:, :-1]
        com_mask = grew
        com = (l_com * grew).sum(1)
    total = alpha * rel + (1.0 - alpha) * com
    return LossTerms(total.mean(), rel.mean(), com.mean(), com_mask)


def bounded_pose_loss(pred: torch.Tensor, target: torch.Tensor, alpha: float, window: int, delta: float = 1.0, zeta: float = 100.0) -> torch.Tensor:
    """Scalar L_total (Eq. 3) averaged over the batch; see ``bounded_pose_loss_terms``."""
    return bounded_pose_loss_terms(pred, target, alpha, window, delta, zeta).total
