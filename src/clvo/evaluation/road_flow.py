"""Optical flow scored on the road ahead against the flow the true motion gives it, for frames that
have ground-truth poses but no flow labels (real KITTI).

The label-free scores (photometric and census error after warping) reward a flow for making the
frames agree, not for being the motion: on rendered pairs whose true flow is known they rank OpenCV
DIS ahead of the truth itself (``benchmarks/flow_measures.py``). The road needs no labels: the lane
ahead is a plane ``n . X = h`` in the first camera (``h`` the camera's height, ``n`` the road's
downward normal for the camera's pitch over it), so a motion ``X2 = R X1 + t`` moves its pixels by
the homography ``K (R + t n^T / h) K^-1``. The along-flow ratio there, estimate over road flow, is
the reading a monocular model takes its metric scale from; 1 is right, zero flow scores 0.
"""

import numpy as np

from ..baselines.road import motion_pitch, road_normal


def camera_motion(T_1_2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, t) with ``X2 = R X1 + t`` of the pose ``T_1_2`` (4, 4) of camera 2 in camera 1's frame."""
    R12, t12 = T_1_2[:3, :3], T_1_2[:3, 3]
    return R12.T, -R12.T @ t12


def pose_pitch(poses: np.ndarray, min_step: float = 0.1) -> float:
    """The camera's pitch (radians, down) over the road from its own motion: the median over steps of
    at least ``min_step`` metres of the pitch that makes each step run along the road (a car drives
    along its road); NaN where no step is that long."""
    steps = np.linalg.inv(poses[:-1]) @ poses[1:]
    pitches = [motion_pitch(*camera_motion(T)) for T in steps if np.linalg.norm(T[:3, 3]) >= min_step]
    return float(np.nanmedian(pitches)) if pitches else float("nan")


def lane_ahead(K: np.ndarray, size: tuple[int, int], height: float, pitch: float, near: float = 5.0, far: float = 20.0,
               half_width: float = 1.5) -> np.ndarray:
    """(H, W) bool: the pixels whose ray meets the road ``near`` to ``far`` metres ahead and within
    ``half_width`` metres of the camera's centre line (the lane the car drives in)."""
    H, W = size
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    n = road_normal(pitch)
    down = rays @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        X = rays * (height / down)[..., None]
    ahead = X @ np.array([0.0, -np.sin(pitch), np.cos(pitch)])  # along the road, level with it
    across = X[..., 0]
    return (down > 1e-9) & (ahead >= near) & (ahead <= far) & (np.abs(across) <= half_width)


def motion_homography(K: np.ndarray, T_1_2: np.ndarray, height: float, pitch: float) -> np.ndarray:
    """(3, 3) homography by which the motion ``T_1_2`` moves the pixels of a road plane ``height``
    metres below a camera pitched ``pitch`` radians down over it."""
    R, t = camera_motion(T_1_2)
    return K @ (R + np.outer(t, road_normal(pitch)) / height) @ np.linalg.inv(K)


def road_flow(K: np.ndarray, T_1_2: np.ndarray, size: tuple[int, int], height: float, pitch: float) -> np.ndarray:
    """(H, W, 2) flow in pixels of :func:`motion_homography` (meaningful where the road is:
    :func:`lane_ahead`)."""
    Hm = motion_homography(K, T_1_2, height, pitch)
    H, W = size
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    x = np.stack([u, v, np.ones_like(u)], -1) @ Hm.T
    return np.stack([x[..., 0] / x[..., 2] - u, x[..., 1] / x[..., 2] - v], -1)


def road_flow_scores(flows: np.ndarray, roads: np.ndarray, masks: np.ndarray, min_flow: float = 0.25) -> dict:
    """Over the masked pixels of pairs (P, H, W, 2) of estimated and road flows and (P, H, W) masks:
    ``epe``, the mean end-point error against the road's flow (px); ``ratio``, the median along-flow
    ratio (estimate projected on the road's flow over its length, where that is at least
    ``min_flow`` px); ``pixels``, how many were scored."""
    m = np.asarray(masks, bool)
    est, road = np.asarray(flows, np.float64)[m], np.asarray(roads, np.float64)[m]
    if not len(est):
        return {"epe": float("nan"), "ratio": float("nan"), "pixels": 0}
    length2 = (road**2).sum(-1)
    keep = length2 >= min_flow**2
    ratio = (est[keep] * road[keep]).sum(-1) / length2[keep]
    return {"epe": float(np.linalg.norm(est - road, axis=-1).mean()), "ratio": float(np.median(ratio)) if keep.any() else float("nan"),
            "pixels": int(m.sum())}


def road_pairs(K: np.ndarray, poses: np.ndarray, pairs: list[int], size: tuple[int, int], height: float,
               pitch: float | None = None, min_step: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """The road's flow (P, H, W, 2) and the lane ahead that lands inside the second image (P, H, W)
    for pairs ``(k, k + 1)`` of a sequence's camera-to-world ``poses``; a pair that moves less than
    ``min_step`` metres has an empty mask (its road flow is too small to score). ``pitch`` None: the
    sequence's :func:`pose_pitch`."""
    pitch = pose_pitch(poses) if pitch is None else pitch
    lane = lane_ahead(K, size, height, 0.0 if np.isnan(pitch) else pitch)
    H, W = size
    v, u = np.mgrid[0:H, 0:W]
    flows, masks = np.zeros((len(pairs), H, W, 2)), np.zeros((len(pairs), H, W), bool)
    for i, k in enumerate(pairs):
        T = np.linalg.inv(poses[k]) @ poses[k + 1]
        if np.isnan(pitch) or np.linalg.norm(T[:3, 3]) < min_step:
            continue
        flows[i] = road_flow(K, T, size, height, pitch)
        x, y = u + flows[i, ..., 0], v + flows[i, ..., 1]
        masks[i] = lane & (x >= 0) & (x <= W - 1) & (y >= 0) & (y <= H - 1)
    return flows, masks
