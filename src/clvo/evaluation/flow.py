"""Optical-flow accuracy as KITTI 2015 reports it: the end-point error (EPE, px) averaged over
valid pixels, and Fl-all, the share of valid pixels whose error exceeds both 3 px and 5 % of the
true flow's length."""

import numpy as np


def flow_errors(estimate: np.ndarray, truth: np.ndarray, valid: np.ndarray) -> dict:
    """``estimate`` and ``truth`` (..., H, W, 2) in pixels, ``valid`` (..., H, W): sums that add up
    over pairs (``epe_sum``, ``outliers``, ``pixels``) and their ratios (``epe``, ``fl_all_pct``)."""
    est = np.asarray(estimate, np.float64)
    gt = np.asarray(truth, np.float64)
    valid = np.asarray(valid, bool)
    err = np.linalg.norm(est - gt, axis=-1)[valid]
    mag = np.linalg.norm(gt, axis=-1)[valid]
    out = {"epe_sum": float(err.sum()), "outliers": int(((err > 3.0) & (err > 0.05 * mag)).sum()), "pixels": int(valid.sum())}
    return finish(out)


def finish(sums: dict) -> dict:
    n = max(sums["pixels"], 1)
    return dict(sums, epe=sums["epe_sum"] / n, fl_all_pct=100.0 * sums["outliers"] / n)


def flow_to_color(flow: np.ndarray, max_magnitude: float | None = None) -> np.ndarray:
    """(H, W, 2) flow -> (H, W, 3) uint8 RGB on the usual colour wheel: hue is the direction,
    saturation the length relative to ``max_magnitude`` (default: the largest length)."""

    u, v = flow[..., 0], flow[..., 1]
    mag = np.hypot(u, v)
    top = max_magnitude or max(float(mag.max()), 1e-6)
    hue = (np.arctan2(-v, -u) / np.pi + 1.0) / 2.0  # 0..1
    sat = np.clip(mag / top, 0.0, 1.0)
    h6 = hue * 6.0
    i = np.floor(h6).astype(int) % 6
    f = h6 - np.floor(h6)
    p, q, t = 1 - sat, 1 - sat * f, 1 - sat * (1 - f)
    one = np.ones_like(sat)
    r = np.choose(i, [one, q, p, p, t, one])
    g = np.choose(i, [t, one, one, q, p, p])
    b = np.choose(i, [p, p, t, one, one, q])
    return (np.stack([r, g, b], -1) * 255).round().astype(np.uint8)
