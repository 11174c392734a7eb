"""Metric scale from the road in front of the car, read densely: the step length that makes the road
plane's homography warp one frame onto the other.

Triangulating tracked corners and fitting a plane to them (as VISO2-M does) needs corners on the
road, and asphalt has few that a tracker keeps: on KITTI's highway most frames' plane rests on a
handful of points. Every road pixel with some texture votes here instead. For the road plane
``n . X = h`` in the first camera (``n`` the road's downward normal, ``h`` the camera height) and
the motion ``X1 = R X0 + s t`` with unit ``t``, the road moves by the homography
``K (R + s t n^T / h) K^-1``; ``s`` is the step that makes the warped road agree with the first
frame, under a truncated absolute difference of high-passed images (exposure changes and the cars
and shadows in the region cost little), found on a grid and refined. The road's normal comes from the
motion: a car drives along its road, so the translation's pitch is the camera's pitch over it
(:func:`motion_pitch`; a degree of pitch is worth about 10 % of scale).

A road is a plane only locally: where it bends through a dip or over a crest, :func:`road_profile`
takes it from the path the car then drives, and :func:`profile_cost` moves each road pixel by its
depth on that road instead of by the plane's homography.
"""

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class RoadRegion:
    """The pixels searched for the road: a trapezoid ahead of the car below the horizon, at a
    reduced resolution (``K`` already scaled to it)."""

    K: np.ndarray
    rows: slice
    cols: slice
    mask: np.ndarray  # inside the box (rows, cols)


def road_region(shape: tuple[int, int], K: np.ndarray, factor: float = 0.5, below_horizon: float = 0.12,
                top_width: float = 0.3) -> RoadRegion:
    """The trapezoid from ``below_horizon`` (tangent of the angle below the optical axis) down to the
    bottom row, ``top_width`` of the image wide at its top and nearly the image's width at the bottom,
    for frames of ``shape`` (full resolution) resampled by ``factor``."""
    Ks = K.astype(np.float64).copy()
    Ks[:2] *= factor
    h, w = int(round(shape[0] * factor)), int(round(shape[1] * factor))
    top = int(min(max(Ks[1, 2] + below_horizon * Ks[1, 1], 0.5 * h), h - 8))
    cx = Ks[0, 2]
    corners = np.array([[cx - top_width / 2 * w, top], [cx + top_width / 2 * w, top], [0.95 * w, h - 1], [0.05 * w, h - 1]])
    full = np.zeros((h, w), np.uint8)
    cv2.fillConvexPoly(full, np.round(corners).astype(np.int32), 1)
    r, c = np.nonzero(full)
    rows, cols = slice(int(r.min()), int(r.max()) + 1), slice(int(c.min()), int(c.max()) + 1)
    return RoadRegion(Ks, rows, cols, full[rows, cols].astype(bool))


def highpass(grey: np.ndarray, factor: float = 0.5, sigma: float = 3.0) -> np.ndarray:
    """The frame resampled by ``factor`` (area average) less its local mean: texture, without the
    exposure and the slow shading that differ between frames."""
    g = grey.astype(np.float32) / (255.0 if grey.dtype == np.uint8 else 1.0)
    if factor != 1.0:
        g = cv2.resize(g, None, fx=factor, fy=factor, interpolation=cv2.INTER_AREA)
    return g - cv2.GaussianBlur(g, (0, 0), sigma)


def road_normal(pitch: float) -> np.ndarray:
    """The road's downward unit normal in the camera frame (y down, z ahead) of a camera pitched
    ``pitch`` radians down."""
    return np.array([0.0, np.cos(pitch), np.sin(pitch)])


def motion_pitch(R: np.ndarray, t: np.ndarray) -> float:
    """The pitch (radians, down) of a camera whose motion ``X1 = R X0 + t`` runs parallel to the road,
    forwards or backwards."""
    c = -R.T @ np.asarray(t, np.float64).ravel()
    return float(np.arctan(-c[1] / c[2])) if abs(c[2]) > 1e-9 else float("nan")


def road_cost(I0: np.ndarray, I1: np.ndarray, region: RoadRegion, R: np.ndarray, t: np.ndarray, step: float, pitch: float,
              height: float, truncate: float = 0.1) -> float:
    """Mean truncated absolute difference over the road region between ``I0`` and ``I1`` warped by the
    road's homography for the step ``step`` (metres along the unit ``t``); inf where the warp leaves
    too little of the region inside ``I1``."""
    K = region.K
    H = K @ (R + np.outer(step * t, road_normal(pitch)) / height) @ np.linalg.inv(K)
    box = np.array([[1.0, 0.0, region.cols.start], [0.0, 1.0, region.rows.start], [0.0, 0.0, 1.0]])
    size = (region.cols.stop - region.cols.start, region.rows.stop - region.rows.start)
    warped = cv2.warpPerspective(I1, H @ box, size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                 borderMode=cv2.BORDER_CONSTANT, borderValue=np.nan)
    return _warped_cost(I0, warped, region, truncate)


def _warped_cost(I0: np.ndarray, warped: np.ndarray, region: RoadRegion, truncate: float) -> float:
    """Mean truncated absolute difference between ``I0``'s road region and the second frame warped onto
    it (NaN outside the second frame); inf where too little of the region is left."""
    d = np.abs(warped[region.mask] - I0[region.rows, region.cols][region.mask])
    d = d[np.isfinite(d)]
    if len(d) < 0.3 * region.mask.sum():
        return float("inf")
    return float(np.mean(np.minimum(d, truncate)))


@dataclass(frozen=True)
class RoadStep:
    step: float  # metres from the first frame to the second
    contrast: float  # 1 - the best cost over the cost of standing still: how much the road told


def road_step(I0: np.ndarray, I1: np.ndarray, region: RoadRegion, R: np.ndarray, t: np.ndarray, height: float, pitch: float,
              max_step: float, depths: np.ndarray | None = None) -> RoadStep | None:
    """The step that best aligns the road of two high-passed frames under the motion ``(R, unit t)`` of
    a camera ``height`` above the road and pitched ``pitch`` over it: a grid of 41 steps up to
    ``max_step``, refined between the best one's neighbours. None where the road's image did not
    change, or the best step is at the end of the search. ``depths``: the road's per-row depths
    (:func:`profile_depths`) instead of the plane."""
    from scipy.optimize import minimize_scalar

    t = np.asarray(t, np.float64).ravel()
    t = t / (np.linalg.norm(t) + 1e-12)
    if depths is None:
        def cost(s):
            return road_cost(I0, I1, region, R, t, s, pitch, height)
    else:
        RX = road_points(region, depths) @ R.T

        def cost(s):
            return profile_cost(I0, I1, region, RX, t, s)
    grid = np.linspace(0.0, max_step, 41)
    costs = np.array([cost(s) for s in grid])
    finite = np.isfinite(costs)
    if not finite.any():
        return None
    i = int(np.argmin(np.where(finite, costs, np.inf)))
    if i == len(grid) - 1:
        return None
    res = minimize_scalar(lambda s: min(cost(s), 1.0), bounds=(grid[max(i - 1, 0)], grid[i + 1]),
                          method="bounded", options={"xatol": 1e-4})
    step, best = float(res.x), min(float(res.fun), costs[i])
    still = costs[0] if finite[0] else costs[finite].max()
    if not 0.0 < step < max_step or still < 1e-4:  # the road's image did not change at all
        return None
    return RoadStep(step, float(1.0 - best / still))


def road_profile(ahead: np.ndarray, height: float, pitch: float, max_slope: float = 0.0175, max_bend: float = 1e-3) -> np.ndarray:
    """The road's height profile ahead of a camera, (M, 2) samples of (depth z, y) in its frame (y down).
    A car drives on the road it sees: where the road bends through a dip or over a crest, the plane of
    the car's tangent puts the road 6-14 m ahead, where its pixels are, centimetres off (a 1 % change
    of grade over 10 m: 5 cm, 3 % of scale), and the path the car then drives says where the road was.
    The road lies ``height`` below each later camera of the path ``ahead`` ((M, 4, 4) camera-to-reference
    poses, the first the identity) along its road normal (``pitch``), followed until the path turns
    out of the view ahead (in a corner the road it drives next is beside the pixels straight ahead);
    its departure from the plane over the first 25 m is fitted as ``a z + b z^2``, ``|a|`` at most
    ``max_slope`` (a degree) and ``|b|`` at most ``max_bend`` per metre (a vertical curve of 500 m
    radius: a path's own errors, a pitch drifting by hundredths of a degree a frame, look like a
    bend too), and beyond the path the road runs on parallel to the plane."""
    n = road_normal(pitch)
    P = ahead[:, :3, 3] + height * (ahead[:, :3, :3] @ n)
    P = P[: np.argmin(np.append(np.abs(P[:, 0]) <= 0.25 * np.abs(P[:, 2]) + 1.0, False))]  # until the path turns out of sight
    _, keep = np.unique(np.floor(np.maximum.accumulate(P[:, 2]) / 0.25), return_index=True)  # forward progress, a sample per 25 cm
    z, y = P[keep, 2], P[keep, 1]

    def plane(z):
        return (height - z * np.sin(pitch)) / np.cos(pitch)

    off = np.clip(y - plane(z), -0.1 * np.abs(z), 0.1 * np.abs(z))  # no sample leaves the plane by more than 10 cm a metre
    near = (z > 0.5) & (z < 25.0)
    a = b = 0.0
    if near.sum() >= 3 and z[near].max() > 5.0:
        a, b = np.linalg.lstsq(np.stack([z[near], z[near] ** 2], 1), off[near], rcond=None)[0]
        a, b = float(np.clip(a, -max_slope, max_slope)), float(np.clip(b, -max_bend, max_bend))
    zs = np.arange(0.0, max(float(z[near].max()) if near.any() else 0.0, 1.0) + 1e-9, 0.5)
    zs = np.concatenate([zs, zs[-1] + np.array([50.0, 500.0])])
    zc = np.minimum(zs, zs[-3])
    return np.stack([zs, plane(zs) + a * zc + b * zc**2], 1)


def profile_depths(region: RoadRegion, profile: np.ndarray, iters: int = 12) -> np.ndarray:
    """The depth (z) at which each row of ``region`` meets the road of ``profile`` (:func:`road_profile`;
    the road's height constant across the lane), by fixed-point iteration from the nearest sample's
    plane: the ray of normalised row ``v`` meets it where ``z v = y(z)``. NaN for rows above it."""
    v = (np.arange(region.rows.start, region.rows.stop) - region.K[1, 2]) / region.K[1, 1]
    z = np.where(v > 1e-3, profile[0, 1] / np.maximum(v, 1e-3), np.nan)
    for _ in range(iters):
        z = np.interp(z, profile[:, 0], profile[:, 1]) / np.maximum(v, 1e-3)
    return np.where((v > 1e-3) & (z > 0), z, np.nan)


def road_points(region: RoadRegion, depths: np.ndarray) -> np.ndarray:
    """The road's point (rows, cols, 3) under each pixel of ``region``'s box, for per-row ``depths``
    (:func:`profile_depths`), in the first camera's frame."""
    K = region.K
    xn = (np.arange(region.cols.start, region.cols.stop, dtype=np.float64)[None, :] - K[0, 2]) / K[0, 0]
    yn = (np.arange(region.rows.start, region.rows.stop)[:, None] - K[1, 2]) / K[1, 1]
    return np.stack(np.broadcast_arrays(xn * depths[:, None], yn * depths[:, None], depths[:, None]), -1)


def profile_cost(I0: np.ndarray, I1: np.ndarray, region: RoadRegion, RX: np.ndarray, t: np.ndarray, step: float,
                 truncate: float = 0.1) -> float:
    """:func:`road_cost` for a road that is not a plane: ``RX``, its points (:func:`road_points`) turned by
    the motion's rotation, move to where the step ``step`` along ``t`` takes them, in place of the plane's
    homography."""
    K = region.K
    X = RX + step * t
    with np.errstate(invalid="ignore", divide="ignore"):
        front = X[..., 2] > 0.1
        mx = np.where(front, K[0, 0] * X[..., 0] / X[..., 2] + K[0, 2], -1e4).astype(np.float32)
        my = np.where(front, K[1, 1] * X[..., 1] / X[..., 2] + K[1, 2], -1e4).astype(np.float32)
    mx, my = np.nan_to_num(mx, nan=-1e4), np.nan_to_num(my, nan=-1e4)
    warped = cv2.remap(I1, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=np.nan)
    return _warped_cost(I0, warped, region, truncate)
