"""Feature tracking shared by the baselines: grid-spread corners tracked by pyramidal KLT with a
forward-backward check."""

import cv2
import numpy as np

LK = dict(winSize=(21, 21), maxLevel=3, criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


def detect(grey: np.ndarray, n: int, quality: float = 0.01, min_distance: int = 7, mask: np.ndarray | None = None) -> np.ndarray:
    """Up to ``n`` Shi-Tomasi corners, (N, 2) float32."""
    pts = cv2.goodFeaturesToTrack(grey, n, quality, min_distance, mask=mask)
    return np.zeros((0, 2), np.float32) if pts is None else pts.reshape(-1, 2)


def detect_spread(grey: np.ndarray, n: int, road_from: float | None = None) -> np.ndarray:
    """Corners over the whole image plus, below ``road_from`` (a fraction of the height), a second
    low-threshold pass so that the road, where the ground plane is fitted, keeps features."""
    pts = detect(grey, n)
    if road_from is not None:
        mask = np.zeros(grey.shape, np.uint8)
        mask[int(road_from * grey.shape[0]) :] = 255
        road = detect(grey, n // 2, quality=0.001, min_distance=5, mask=mask)
        pts = np.concatenate([pts, road])
    return pts.astype(np.float32)


def track(prev: np.ndarray, cur: np.ndarray, pts: np.ndarray, fb_tol: float = 0.5, return_mask: bool = False):
    """KLT from ``prev`` to ``cur`` with a backward check; returns (kept previous, tracked) points,
    and with ``return_mask`` also which of ``pts`` were kept."""
    if len(pts) == 0:
        return (pts, pts, np.zeros(0, bool)) if return_mask else (pts, pts)
    p1, st, _ = cv2.calcOpticalFlowPyrLK(prev, cur, pts.reshape(-1, 1, 2), None, **LK)
    p0, st2, _ = cv2.calcOpticalFlowPyrLK(cur, prev, p1, None, **LK)
    ok = (st.ravel() == 1) & (st2.ravel() == 1) & (np.linalg.norm(p0.reshape(-1, 2) - pts, axis=1) < fb_tol)
    if return_mask:
        return pts[ok], p1.reshape(-1, 2)[ok], ok
    return pts[ok], p1.reshape(-1, 2)[ok]
