"""Losses that score a relative pose against optical flow without ground truth.

Correspondences are pixels ``p1`` of frame t-1 and ``p1 + flow`` = ``p2`` of frame t; the pose is
T_{t-1,t} (docs/design.md), which maps points of frame t into frame t-1: X1 = R X2 + t.

- The epipolar (Sampson) distance of every correspondence to E = [t]_x R, in pixels, with t
  normalised: it fixes rotation and the direction of travel but not the scale.
- The road's homography: points of a plane n . X2 = h (n the road's unit normal in the camera
  frame, pointing down; h the camera's height) move as H = K (R + t n^T / h) K^-1, so the flow of
  the road below the horizon fixes the scale of t as well.
"""

import torch

from ..geometry.so3 import skew


def homogeneous(p: torch.Tensor) -> torch.Tensor:
    return torch.cat([p, torch.ones_like(p[..., :1])], -1)


def sampson_px(T: torch.Tensor, p1: torch.Tensor, p2: torch.Tensor, K: torch.Tensor, eps: float = 1e-3) -> torch.Tensor:
    """(B, N) Sampson distances (pixels at the focal length K[0, 0]) of correspondences
    p1 (B, N, 2) in frame t-1 and p2 in frame t under relative poses T (B, 4, 4). The translation is
    normalised (``eps`` metres keeps a standstill finite), so a shorter t cannot lower the loss."""
    R, t = T[:, :3, :3], T[:, :3, 3]
    t = t / torch.sqrt((t * t).sum(-1, keepdim=True) + eps**2)
    E = skew(t) @ R
    Kinv = torch.linalg.inv(K)
    x1, x2 = homogeneous(p1) @ Kinv.T, homogeneous(p2) @ Kinv.T
    Ex2 = x2 @ E.transpose(1, 2)
    Etx1 = x1 @ E
    num = (x1 * Ex2).sum(-1)
    den = Ex2[..., 0] ** 2 + Ex2[..., 1] ** 2 + Etx1[..., 0] ** 2 + Etx1[..., 1] ** 2
    return K[0, 0] * num.abs() / torch.sqrt(den + 1e-12)


def road_normal(pitch: torch.Tensor, roll: torch.Tensor) -> torch.Tensor:
    """Unit normal of the road in the camera frame (y down): (0, 1, 0) for a level camera, tilted
    by the camera's pitch (positive looks down) and roll."""
    return torch.stack([-torch.sin(roll) * torch.cos(pitch), torch.cos(roll) * torch.cos(pitch), torch.sin(pitch)])


def road_px(T: torch.Tensor, p1: torch.Tensor, p2: torch.Tensor, K: torch.Tensor, normal: torch.Tensor, height: float) -> torch.Tensor:
    """(B, N) distances in pixels between p1 and p2 mapped into frame t-1 by the road's homography
    under T (B, 4, 4): zero where the flow is the road's and T is right to scale."""
    R, t = T[:, :3, :3], T[:, :3, 3]
    H = K @ (R + t[:, :, None] * normal[None, None, :] / height) @ torch.linalg.inv(K)
    q = homogeneous(p2) @ H.transpose(1, 2)
    q = q[..., :2] / q[..., 2:].clamp_min(1e-6)
    return (q - p1).norm(dim=-1)


def cauchy(r: torch.Tensor, scale: float) -> torch.Tensor:
    """The Cauchy (Lorentzian) robust cost: quadratic near zero, logarithmic for outliers."""
    return torch.log1p((r / scale) ** 2)
