"""A VISO2-S-like stereo VO: features of the left image matched into the right one along the
rectified rows give depth from the baseline; tracked into the next left frame, PnP in RANSAC
gives the motion, refined on the inliers."""

import time
from dataclasses import dataclass

import cv2
import numpy as np

from .features import detect_spread, track

LK_STEREO = dict(winSize=(21, 21), maxLevel=4, criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


@dataclass
class StereoConfig:
    n_features: int = 2000
    max_row_error_px: float = 1.0
    min_disparity_px: float = 1.0
    max_depth_m: float = 60.0
    reprojection_px: float = 1.0
    min_inliers: int = 20
    refine: bool = True


class StereoVO:
    def __init__(self, K: np.ndarray, baseline: float, config: StereoConfig | None = None):
        self.K, self.b, self.cfg = K.astype(np.float64), baseline, config or StereoConfig()

    def _points3d(self, left, right):
        pts = detect_spread(left, self.cfg.n_features)
        if len(pts) == 0:
            return pts, np.zeros((0, 3))
        pr, st, _ = cv2.calcOpticalFlowPyrLK(left, right, pts.reshape(-1, 1, 2), None, **LK_STEREO)
        pr = pr.reshape(-1, 2)
        disp = pts[:, 0] - pr[:, 0]
        ok = (st.ravel() == 1) & (np.abs(pr[:, 1] - pts[:, 1]) < self.cfg.max_row_error_px) & (disp > self.cfg.min_disparity_px)
        z = self.K[0, 0] * self.b / np.where(ok, disp, 1.0)
        ok &= z < self.cfg.max_depth_m
        x = (pts[:, 0] - self.K[0, 2]) / self.K[0, 0] * z
        y = (pts[:, 1] - self.K[1, 2]) / self.K[1, 1] * z
        return pts[ok], np.stack([x, y, z], 1)[ok]

    def run(self, pairs, progress: bool = False, total: int | None = None):
        """(N, 4, 4) camera-to-world poses and a per-frame log for an iterable of (left, right) grey frames."""
        from tqdm import tqdm

        poses, log = [np.eye(4)], []
        prev, last_rel = None, np.eye(4)
        for k, (left, right) in enumerate(tqdm(pairs, disable=not progress, desc="stereo VO", unit="frame", total=total)):
            t0 = time.perf_counter()
            if prev is None:
                prev = (left, *self._points3d(left, right))
                log.append({"frame": 0, "features": len(prev[1]), "inliers": 0, "state": "init", "time_s": time.perf_counter() - t0})
                continue
            prev_left, pts, X = prev
            p0, p1, keep = track(prev_left, left, pts, return_mask=True)
            X0 = X[keep]
            rel, state, n_inl = last_rel, "ok", 0
            if len(p1) >= self.cfg.min_inliers and len(X0) == len(p1):
                ok, rvec, tvec, inl = cv2.solvePnPRansac(X0, p1, self.K, None, reprojectionError=self.cfg.reprojection_px, iterationsCount=200,
                                                         confidence=0.999, flags=cv2.SOLVEPNP_ITERATIVE)
                n_inl = 0 if inl is None else len(inl)
                if ok and n_inl >= self.cfg.min_inliers:
                    if self.cfg.refine:
                        i = inl.ravel()
                        _, rvec, tvec = cv2.solvePnP(X0[i], p1[i], self.K, None, rvec, tvec, useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
                    T = np.eye(4)
                    T[:3, :3], T[:3, 3] = cv2.Rodrigues(rvec)[0], tvec.ravel()
                    rel = np.linalg.inv(T)
                else:
                    state = "few_inliers"
            else:
                state = "few_tracks"
            poses.append(poses[-1] @ rel)
            last_rel = rel
            prev = (left, *self._points3d(left, right))
            log.append({"frame": k, "features": len(p1), "inliers": int(n_inl), "state": state, "time_s": time.perf_counter() - t0})
        return np.stack(poses), log
