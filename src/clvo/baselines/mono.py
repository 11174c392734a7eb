"""A VISO2-M-like monocular VO: KLT tracks, the five-point essential matrix in RANSAC,
``recoverPose``, and metric scale from the known camera height above a robustly fitted ground
plane (Geiger et al. 2011, as VISO2-M does), smoothed and gated against the accepted history.

A bad frame (too few tracks or inliers, too little parallax, no ground plane) never stops the
run: it gets a constant-velocity guess and a flag in the per-frame log.
"""

import time
from dataclasses import dataclass

import cv2
import numpy as np

from .features import detect_spread, track


@dataclass
class MonoConfig:
    camera_height: float = 1.65
    n_features: int = 1500
    min_tracks: int = 400
    min_inliers: int = 30
    ransac_threshold_px: float = 1.0
    min_parallax_px: float = 0.4
    road_from: float = 0.55  # image rows below this fraction are searched for the ground
    scale_mode: str = "height"  # height | gt (diagnosis only)
    speed_gate: float = 1.6  # accept a scale within [1/g, g] x the median of recently accepted ones
    smooth: int = 3  # median over this many accepted scales
    max_step_m: float = 4.0  # a frame-to-frame motion above this is not plausible (40 m/s at 10 Hz)
    regate_after: int = 8  # after this many rejections in a row the gate re-opens


def fit_ground_height(X: np.ndarray, rng: np.random.Generator, iters: int = 200, tol: float = 0.03) -> float | None:
    """Height of the camera above a plane fitted in RANSAC to points below it (camera frame, y down),
    with the plane's normal within 20 degrees of vertical. Points are in units of the baseline."""
    if len(X) < 10:
        return None
    best, best_n = None, 0
    scale = np.median(np.abs(X[:, 1])) + 1e-9
    for _ in range(iters):
        s = X[rng.choice(len(X), 3, replace=False)]
        n = np.cross(s[1] - s[0], s[2] - s[0])
        norm = np.linalg.norm(n)
        if norm < 1e-12:
            continue
        n /= norm
        if n[1] < 0:
            n = -n
        if n[1] < np.cos(np.radians(20)):
            continue
        d = n @ s[0]
        inl = np.abs(X @ n - d) < tol * scale
        if inl.sum() > best_n:
            best_n, best = inl.sum(), inl
    if best is None or best_n < 8:
        return None
    P = X[best]
    c = P.mean(0)
    _, _, vt = np.linalg.svd(P - c)
    n = vt[-1] if vt[-1][1] > 0 else -vt[-1]
    return float(n @ c)


class MonoVO:
    def __init__(self, K: np.ndarray, config: MonoConfig | None = None, seed: int = 0):
        self.K, self.cfg = K.astype(np.float64), config or MonoConfig()
        self.rng = np.random.default_rng(seed)
        self._rejected = 0

    def run(self, frames, gt_poses: np.ndarray | None = None, progress: bool = False):
        """(N, 4, 4) camera-to-world poses and a per-frame log for an iterable of grey frames."""
        from tqdm import tqdm

        cfg = self.cfg
        poses, log = [np.eye(4)], []
        prev, pts = None, None
        last_rel = np.eye(4)
        scales: list[float] = []
        for k, grey in enumerate(tqdm(frames, disable=not progress, desc="mono VO", unit="frame")):
            t0 = time.perf_counter()
            if prev is None:
                prev, pts = grey, detect_spread(grey, cfg.n_features, cfg.road_from)
                log.append({"frame": 0, "features": len(pts), "inliers": 0, "state": "init", "scale": float("nan"), "time_s": time.perf_counter() - t0})
                continue
            p0, p1 = track(prev, grey, pts)
            rel, state, n_inl, scale = last_rel, "ok", 0, float("nan")
            parallax = float(np.median(np.linalg.norm(p1 - p0, axis=1))) if len(p0) else 0.0
            if len(p0) < cfg.min_inliers:
                state = "few_tracks"
            elif parallax < cfg.min_parallax_px:
                state = "no_parallax"
                rel = np.eye(4) if parallax < 0.1 else last_rel
            else:
                E, mask = cv2.findEssentialMat(p0, p1, self.K, cv2.USAC_ACCURATE, 0.999, cfg.ransac_threshold_px)
                if E is None or E.shape != (3, 3):
                    E, mask = cv2.findEssentialMat(p0, p1, self.K, cv2.RANSAC, 0.999, cfg.ransac_threshold_px)
                if E is None or E.shape != (3, 3):
                    state = "no_essential"
                else:
                    n_inl, R, t, mask = cv2.recoverPose(E, p0, p1, self.K, mask=mask)
                    if n_inl < cfg.min_inliers:
                        state = "few_inliers"
                    else:
                        scale, state = self._scale(p0, p1, R, t, mask, scales, gt_poses, k)
                        if np.isfinite(scale):
                            T = np.eye(4)
                            T[:3, :3], T[:3, 3] = R, t.ravel() * scale
                            rel = np.linalg.inv(T)
                        else:
                            T = np.eye(4)
                            T[:3, :3] = R
                            rel = np.linalg.inv(T)
                            rel[:3, 3] = last_rel[:3, 3]
            poses.append(poses[-1] @ rel)
            last_rel = rel
            if len(p1) < cfg.min_tracks:
                p1 = np.concatenate([p1, detect_spread(grey, cfg.n_features, cfg.road_from)])
            prev, pts = grey, p1.astype(np.float32)
            log.append({"frame": k, "features": len(p0), "inliers": int(n_inl), "state": state, "scale": scale, "time_s": time.perf_counter() - t0})
        return np.stack(poses), log

    def _scale(self, p0, p1, R, t, mask, scales, gt_poses, k):
        cfg = self.cfg
        if cfg.scale_mode == "gt":
            if gt_poses is None:
                raise ValueError("--scale gt needs ground-truth poses")
            return float(np.linalg.norm((np.linalg.inv(gt_poses[k - 1]) @ gt_poses[k])[:3, 3])), "ok_gt_scale"
        inl = mask.ravel() > 0
        P1 = self.K @ np.hstack([np.eye(3), np.zeros((3, 1))])
        P2 = self.K @ np.hstack([R, t])
        Xh = cv2.triangulatePoints(P1, P2, p0[inl].T.astype(np.float64), p1[inl].T.astype(np.float64))
        X = (Xh[:3] / Xh[3]).T
        below = (X[:, 2] > 0) & (X[:, 1] > 0) & (p0[inl][:, 1] > cfg.road_from * 2 * self.K[1, 2])
        h = fit_ground_height(X[below], self.rng)
        if h is None or h <= 0:
            return self._fallback(scales), "no_ground"
        s = cfg.camera_height / h
        if not s < cfg.max_step_m:
            return self._fallback(scales), "scale_implausible"
        if len(scales) >= 3 and self._rejected < cfg.regate_after:
            ref = float(np.median(scales[-10:]))
            if not (ref / cfg.speed_gate < s < ref * cfg.speed_gate):
                self._rejected += 1
                return self._fallback(scales), "scale_gated"
        self._rejected = 0
        scales.append(s)
        return float(np.median(scales[-cfg.smooth:])), "ok"

    @staticmethod
    def _fallback(scales):
        return float(np.median(scales[-3:])) if scales else float("nan")
