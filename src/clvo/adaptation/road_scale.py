"""A model's poses with their metric scale read off the road, without any training: ``clvo infer
--camera-height``.

On real frames a CL-VO trained on renders reads its rotation and direction of travel better than its
speed (README, "Your own camera": the shipped model reads the real highway clip at 0.66 of its path).
A camera on a car sees the road, and the road's motion between two frames is a homography that the
camera's height fixes to scale (``geometry.road_px``). Each pair's translation keeps the model's
rotation and direction; its length is the one under which that homography best explains the road's
correspondences (aligned on the road's pixels, ``road_alignment``; the Cauchy cost of ``clvo adapt``'s
road term), searched over a grid. The length's ratio to the model's own is smoothed by a running
median over ``AdaptConfig.scale_window`` pairs; a pair without road texture keeps the ratio of its
neighbours, or the model's length where none has one.

Chosen on the rendered validation replays of ``benchmarks/adapt_validation.py`` (never 06 or 01,
the real test clips): mean ATE after Sim(3) 2.696 m as the model reads them, 2.175 with each pair's
own length, 2.107 with the median over 5 pairs, 2.114 over 9 (``benchmarks/road_scale_validation.py``).
"""

import numpy as np
import torch

from ..geometry import pose_to_matrix
from .config import AdaptConfig
from .geometry import cauchy, road_normal, road_px

MIN_ROAD_POINTS = 50  # a pair whose road has fewer consistent points has no length of its own
COARSE = torch.cat([torch.zeros(1), torch.logspace(np.log10(0.005), np.log10(8.0), 64)])  # metres a frame


def _costs(T: torch.Tensor, u: torch.Tensor, lengths: torch.Tensor, c, K: torch.Tensor, normal: torch.Tensor, cfg: AdaptConfig) -> torch.Tensor:
    """(P, S) road costs of pairs ``T`` (P, 4, 4) with their translations set to ``lengths`` (P, S)
    along the unit directions ``u`` (P, 3)."""
    P, S = lengths.shape
    Ts = T[:, None].expand(P, S, 4, 4).clone()
    Ts[:, :, :3, 3] = u[:, None] * lengths[..., None]
    rep = lambda x: x[:, None].expand(P, S, *x.shape[1:]).reshape(P * S, *x.shape[1:])  # noqa: E731
    r = road_px(Ts.reshape(P * S, 4, 4), rep(c.r1), rep(c.r2), K, normal, cfg.camera_height)
    rw = rep(c.rw)
    return ((cauchy(r, cfg.robust_px) * rw).sum(-1) / rw.sum(-1).clamp_min(1)).reshape(P, S)


@torch.no_grad()
def road_lengths(rel: np.ndarray, c, K: np.ndarray, pitch: float, cfg: AdaptConfig, chunk: int = 8) -> np.ndarray:
    """(P,) metres: each pair's translation length under which the road's homography best explains
    its road correspondences ``c`` (``adapt.Correspondences``), the rotation and direction those of
    ``rel`` (P, 6); NaN where the road has under ``MIN_ROAD_POINTS`` points. A grid of 65 lengths
    (0 and 5 mm to 8 m, 12 % apart), then 33 within a step of the best (under 1 % apart)."""
    T = pose_to_matrix(torch.as_tensor(rel, dtype=torch.float32))
    t = T[:, :3, 3]
    u = t / t.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    Kt = torch.as_tensor(K, dtype=torch.float32)
    normal = road_normal(torch.tensor(float(pitch)), torch.tensor(0.0))
    out = np.full(len(rel), np.nan)
    for s in range(0, len(rel), chunk):
        idx = slice(s, s + chunk)
        sub = c.pairs(idx)
        n = len(sub.rw)
        coarse = _costs(T[idx], u[idx], COARSE.expand(n, -1), sub, Kt, normal, cfg)
        k = coarse.argmin(1)
        lo, hi = COARSE[(k - 1).clamp_min(0)], COARSE[(k + 1).clamp_max(len(COARSE) - 1)]
        fine = lo[:, None] + (hi - lo)[:, None] * torch.linspace(0, 1, 33)[None]
        best = fine.gather(1, _costs(T[idx], u[idx], fine, sub, Kt, normal, cfg).argmin(1, keepdim=True))[:, 0]
        has = sub.rw.sum(1) >= MIN_ROAD_POINTS
        out[s : s + n] = np.where(has.numpy(), best.numpy(), np.nan)
    return out


def road_scaled(rel: np.ndarray, lengths: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """``rel`` (P, 6) with each translation multiplied by the running median (``window`` pairs,
    centred; an even window takes one more) of ``lengths`` over the model's own lengths; and those multipliers (P,). Windows
    without any road length keep the model's."""
    own = np.linalg.norm(rel[:, :3], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(own > 1e-9, lengths / own, np.nan)
    half = max(window, 1) // 2
    padded = np.concatenate([np.full(half, np.nan), ratio, np.full(half, np.nan)])
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    finite = np.isfinite(windows).any(1)
    gain = np.ones(len(rel))
    gain[finite] = np.nanmedian(windows[finite], axis=1)
    out = rel.copy()
    out[:, :3] *= gain[:, None]
    return out, gain
