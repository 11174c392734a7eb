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


def warp_back(img2: np.ndarray, flow: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(image 2 sampled where ``flow`` takes each pixel of image 1 (bilinear), and the mask of
    pixels that land inside image 2) for (H, W) or (H, W, C) images and (H, W, 2) flow."""
    import cv2

    H, W = flow.shape[:2]
    v, u = np.mgrid[0:H, 0:W].astype(np.float32)
    x, y = u + flow[..., 0].astype(np.float32), v + flow[..., 1].astype(np.float32)
    inside = (x >= 0) & (x <= W - 1) & (y >= 0) & (y <= H - 1)
    return cv2.remap(np.asarray(img2, np.float32), x, y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE), inside


def forward_backward_ok(fw, bw_at, relative: float = 0.01, absolute: float = 0.5):
    """Whether each pixel's backward flow, read where its forward flow lands (``bw_at``), brings it
    back: |fw + bw|^2 < relative (|fw|^2 + |bw|^2) + absolute (px^2), UnFlow's occlusion test.
    Flows (..., 2) as numpy arrays or torch tensors."""
    return ((fw + bw_at) ** 2).sum(-1) < relative * ((fw**2).sum(-1) + (bw_at**2).sum(-1)) + absolute


def census(img: np.ndarray, radius: int = 3) -> np.ndarray:
    """(H, W, (2r+1)^2 - 1) bools: is each neighbour in the (2r+1)^2 window brighter than the centre
    (the census transform; edges replicated). Invariant to any monotonic change of brightness."""
    p = np.pad(np.asarray(img, np.float32), radius, mode="edge")
    H, W = img.shape
    bits = [p[radius + dy : radius + dy + H, radius + dx : radius + dx + W] > img
            for dy in range(-radius, radius + 1) for dx in range(-radius, radius + 1) if dy or dx]
    return np.stack(bits, -1)


def unlabeled_errors(grey1: np.ndarray, grey2: np.ndarray, flow: np.ndarray, back: np.ndarray | None = None) -> dict:
    """Flow quality without ground truth, for real frames: over the pixels that land inside image 2,
    the photometric error (mean |I1 - I2(warped)|, grey in [0, 1]) and the census error (share of
    the 48 census bits of a 7x7 window that differ), and with the backward flow ``back`` the share
    of pixels that pass the forward-backward check (:func:`forward_backward_ok` at its defaults).
    Returns sums that add up over pairs and their ratios."""
    g1 = np.asarray(grey1, np.float32) / 255.0
    g2 = np.asarray(grey2, np.float32) / 255.0
    warped, inside = warp_back(g2, flow)
    c1, c2 = census(g1), census(warped)
    out = {"photo_sum": float(np.abs(g1 - warped)[inside].sum()), "census_sum": float((c1 != c2).mean(-1)[inside].sum()),
           "pixels": int(inside.sum()), "fb_ok": 0, "fb_pixels": 0}
    if back is not None:
        ok = forward_backward_ok(flow, warp_back(back, flow)[0])
        out["fb_ok"], out["fb_pixels"] = int((ok & inside).sum()), int(inside.sum())
    return finish_unlabeled(out)


UNLABELED_SUMS = ("photo_sum", "census_sum", "pixels", "fb_ok", "fb_pixels")


def unlabeled_errors_of_pairs(grey1: np.ndarray, grey2: np.ndarray, flows: np.ndarray, backs: np.ndarray) -> dict:
    """:func:`unlabeled_errors` of pairs (P, H, W) grey and (P, H, W, 2) flows, summed over them
    (``UNLABELED_SUMS``, which add up over more pairs) with their ratios."""
    sums = dict.fromkeys(UNLABELED_SUMS, 0)
    for a, b, f, r in zip(grey1, grey2, flows, backs):
        e = unlabeled_errors(a, b, f, r)
        for k in UNLABELED_SUMS:
            sums[k] += e[k]
    return finish_unlabeled(sums)


def finish_unlabeled(sums: dict) -> dict:
    n = max(sums["pixels"], 1)
    return dict(sums, photometric=sums["photo_sum"] / n, census=sums["census_sum"] / n,
                fb_consistent=sums["fb_ok"] / sums["fb_pixels"] if sums["fb_pixels"] else None)
