"""Each pair's rotation and direction of travel refined on the flow, the model's pose as the start:
``clvo infer --refine``.

Where ``clvo adapt`` fits the pose head's weights so that every pair's pose explains the flow, this
fits every pair's own six numbers to the same epipolar term (the Cauchy cost of the Sampson distance
of DIS's forward-backward consistent correspondences, ``geometry.sampson_px``), all pairs at once,
by a fixed number of Adam steps from the model's pose: few enough that the model's pose stays the
start a noisy pair falls back towards. The epipolar term has no scale: each translation keeps the
model's length (the road's scale, ``road_scale``, can set it afterwards).

Chosen on the rendered validation replays of ``benchmarks/adapt_validation.py`` (mean ATE after
Sim(3) with the road's scale): ``benchmarks/road_scale_validation.py``, README "Your own camera".
"""

import numpy as np
import torch

from ..geometry import pose_to_matrix
from .geometry import cauchy, sampson_px


def refine_poses(rel: np.ndarray, c, K: np.ndarray, steps: int, lr: float, robust_px: float = 1.0) -> np.ndarray:
    """``rel`` (P, 6) after ``steps`` Adam steps at ``lr`` on the sum over pairs of each pair's mean
    epipolar cost under the correspondences ``c`` (``adapt.Correspondences``), each translation then
    brought back to its length in ``rel``; a pair without correspondences keeps its pose."""
    x = torch.tensor(rel, dtype=torch.float32, requires_grad=True)
    Kt = torch.as_tensor(K, dtype=torch.float32)
    p1, p2, w = c.p1.cpu(), c.p2.cpu(), c.w.cpu()
    opt = torch.optim.Adam([x], lr=lr)
    for _ in range(steps):
        cost = (cauchy(sampson_px(pose_to_matrix(x), p1, p2, Kt), robust_px) * w).sum(1) / w.sum(1).clamp_min(1)
        opt.zero_grad()
        cost.sum().backward()
        opt.step()
    out = x.detach().double().numpy()
    own, new = np.linalg.norm(rel[:, :3], axis=1, keepdims=True), np.linalg.norm(out[:, :3], axis=1, keepdims=True)
    out[:, :3] *= np.where(new > 1e-12, own / np.maximum(new, 1e-12), 0.0)
    return out
