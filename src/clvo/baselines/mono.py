"""A VISO2-M-like monocular VO: KLT tracks, the five-point essential matrix in RANSAC,
``recoverPose``, and metric scale from the known camera height above a robustly fitted ground
plane (Geiger et al. 2011, as VISO2-M does), smoothed and gated against the accepted history.

Three things keep the scale through a slow start in a turn (as at the start of KITTI 07, where a
frame-to-frame version was off by 2-3x for tens of frames): the reference frame waits (up to
``max_key_gap`` frames) until the tracks' parallax left after undoing the rotation reaches
``key_parallax_px``, VISO2's motion threshold; the gate allows the speed to change by
``max_accel`` m/s^2, not only by a ratio of a history that may date from a stop; and the history
starts, or restarts, only from three scales that agree. The ground is the lowest well-supported
plane (kerbs and pavements are planes too).

Where the essential matrix turns the translation sideways, forward motion refined on the same
tracks is taken instead if it explains nearly as many of them: scenes dominated by one facade have
two motions that fit (the planar ambiguity), and RANSAC's pick between them rotated rendered
replays of KITTI's motions by degrees in one frame.

A frame whose tracks show no translation (a camera turning on the spot, a start from rest)
still shows its rotation: every frame that waits for parallax, and one whose essential matrix
keeps too few tracks in front of both cameras, takes the rotation that turns its tracks' bearings
(:mod:`.rotation`). ``ground="none"`` is for a handheld camera, which sees no road: poses up to
scale, each motion's length carried on from the last by the depths of the tracks both triangulate.

The road is not a plane: through a dip or over a crest the plane of the car's tangent misplaces the
road 6-14 m ahead, where its pixels are, by centimetres (3-4 % of scale at a bend of 500 m radius).
A second pass takes the road there from the path the first pass drove (:func:`.road.road_profile`)
and keeps, frame by frame, whichever of that road and the plane the road's pixels align better.

A bad frame (too few tracks or inliers, too little parallax, no ground plane) never stops the
run: it gets a constant-velocity guess and a flag in the per-frame log.
"""

import time
from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import numpy as np

from ..geometry.np_se3 import matrix_to_rotvec, rotvec_to_matrix, skew
from .features import detect_spread, track
from .road import highpass, motion_pitch, profile_depths, road_profile, road_region, road_step
from .rotation import rotation_only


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
    regate_after: int = 8  # after this many rejections in a row the history restarts from the consistent ones among them
    max_accel: float = 4.0  # m/s^2 the speed may change by between accepted scales, on top of the speed_gate ratio
    frame_dt: float = 0.1  # seconds between frames (KITTI's 10 Hz)
    key_parallax_px: float = 3.0  # rotation-free parallax needed before a motion is estimated; the reference frame waits
    max_key_gap: int = 5  # frames a reference frame may wait for that parallax
    ground_support: float = 0.9  # of the planes with this share of the best plane's inliers, the lowest is the road
    prior_turn_deg: float = 15.0  # a translation this far from straight ahead is checked against forward motion; 0: never
    prior_support: float = 0.8  # forward motion, refined, wins where it keeps this share of the essential matrix's inliers
    flip_backward: bool = True  # a translation backwards is taken forwards (a car; the essential matrix is the same)
    ground: str = "road"  # road: the road's homography over its pixels (baselines.road); points: a plane fitted to triangulated tracks;
    # none: no ground in view (handheld), poses up to scale, each step's length from the depths of the tracks it shares with the last
    rotation_from_tracks: bool = True  # frames without parallax wait for it and take the rotation their tracks show (rotation.py)
    rotation_threshold_px: float = 2.0  # a frame without parallax: the tracks one rotation turns within this are its inliers
    relative_min_tracks: int = 10  # ground none: tracks triangulated in both of two consecutive motions needed to carry the scale on
    road_width_px: int = 608  # the road is compared at this width (wider frames reduced; half of 1216, chosen on the training replays)
    road_pitch_window: int = 15  # the camera's pitch over the road: the median of this many frames' motion pitches
    road_min_contrast: float = 0.15  # a road whose best alignment is not this much better than standing still tells nothing
    road_ahead: bool = True  # a second pass reads the road's profile ahead from the first pass's path (road.road_profile); frames
    # given as an iterator that cannot be read twice get the road's plane


def fit_ground_height(X: np.ndarray, rng: np.random.Generator, iters: int = 200, tol: float = 0.03, lowest_support: float = 0.9) -> float | None:
    """Height of the camera above a plane fitted in RANSAC to points below it (camera frame, y down),
    with the plane's normal within 20 degrees of vertical. Points are in units of the baseline.
    Kerbs, pavements and car sills are planes too, above the road: of the candidate planes with at
    least ``lowest_support`` of the best one's inliers, the lowest (farthest) is taken."""
    if len(X) < 10:
        return None
    candidates = []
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
        candidates.append((int(inl.sum()), d, inl))
    best_n = max((c[0] for c in candidates), default=0)
    if best_n < 8:
        return None
    _, _, best = max((c for c in candidates if c[0] >= lowest_support * best_n), key=lambda c: c[1])
    P = X[best]
    c = P.mean(0)
    _, _, vt = np.linalg.svd(P - c)
    n = vt[-1] if vt[-1][1] > 0 else -vt[-1]
    return float(n @ c)


class MonoVO:
    def __init__(self, K: np.ndarray, config: MonoConfig | None = None, seed: int = 0):
        self.K, self.cfg = K.astype(np.float64), config or MonoConfig()
        if self.cfg.ground not in ("road", "points", "none"):
            raise ValueError(f"ground must be road, points or none, got {self.cfg.ground!r}")
        if self.cfg.scale_mode not in ("height", "gt"):
            raise ValueError(f"scale_mode must be height or gt, got {self.cfg.scale_mode!r}")
        self.seed, self.rng = seed, np.random.default_rng(seed)
        self._scales: list[float] = []  # accepted per-frame steps (m) and their frames; rejected ones since the last accepted
        self._scale_k: list[int] = []
        self._rejected: list[float] = []
        self._rejected_k: list[int] = []
        self._accepted: list[float] = []  # the agreeing scales that started the history, then every accepted step
        self._raw = float("nan")  # the last frame's step from the ground before any gate
        self._pitches: list[float] = []  # the motions' pitches over the road (radians), for its normal
        self._depths = (-1, np.zeros(0, np.int64), np.zeros(0))  # ground none: frame, track ids and depths there (path units)
        self._ahead: np.ndarray | None = None  # the first pass's poses, whose path ahead is the road's profile
        self._plane_fits: dict[tuple[int, int], object] = {}  # the first pass's road-plane fits, by (frame, gap)

    def run(self, frames, gt_poses: np.ndarray | None = None, progress: bool = False, total: int | None = None):
        """(N, 4, 4) camera-to-world poses and a per-frame log for grey frames: one pass, then, with the road's
        scale (``road_ahead``) and frames that can be read again (a list, or an object whose ``__iter__`` reads
        them anew), a second in which the road 6-14 m ahead of each frame, where its pixels are, is not the plane
        of the car's tangent but the road the first pass's path drove on there (:func:`.road.road_profile`)."""
        cfg = self.cfg
        again = cfg.ground == "road" and cfg.road_ahead and cfg.scale_mode == "height" and not isinstance(frames, Iterator)
        self._ahead, self._plane_fits = None, {}
        poses, log = self._run(frames, gt_poses, progress, total, "mono VO, pass 1 of 2" if again else "mono VO")
        if again:
            self._ahead = poses
            poses, log = self._run(frames, gt_poses, progress, total, "mono VO, pass 2 of 2 (the road ahead)")
            self._ahead, self._plane_fits = None, {}
        return poses, log

    def _run(self, frames, gt_poses, progress, total, desc):
        """One pass over the frames.

        Tracks are chained frame to frame but the motion is estimated from a reference frame that is kept until the
        tracks' parallax left after removing the rotation reaches ``key_parallax_px`` (VISO2's motion threshold): at a
        few cm per frame the essential matrix cannot tell translation from rotation and the ground fit is noise. The
        motion found over the gap is spread evenly over its frames."""
        from tqdm import tqdm

        cfg = self.cfg
        self.rng = np.random.default_rng(self.seed)
        cv2.setRNGSeed(self.seed)  # OpenCV's RANSAC draws from a process-wide generator: a run depends on no earlier one
        self._scales, self._scale_k, self._rejected, self._rejected_k, self._accepted = [], [], [], [], []
        self._pitches, region, ref_hp = [], None, None
        self._depths = (-1, np.zeros(0, np.int64), np.zeros(0))
        poses, log, unscaled = [np.eye(4)], [], []
        prev, pts, ref_pts, ref_k, ids, next_id = None, None, None, 0, None, 0
        turns = []  # the rotation from the reference frame to each frame that waited for parallax (None: not found)
        last_rel = np.eye(4)
        for k, grey in enumerate(tqdm(frames, disable=not progress, desc=desc, unit="frame", total=total)):
            t0 = time.perf_counter()
            factor = min(1.0, cfg.road_width_px / grey.shape[1])
            hp = highpass(grey, factor) if cfg.ground == "road" else None
            if prev is None:
                if cfg.ground == "road":
                    region, ref_hp = road_region(grey.shape, self.K, factor), hp
                prev, pts = grey, detect_spread(grey, cfg.n_features, cfg.road_from)
                ref_pts, ids, next_id = pts, np.arange(len(pts)), len(pts)
                log.append({"frame": 0, "features": len(pts), "inliers": 0, "state": "init", "scale": float("nan"), "time_s": time.perf_counter() - t0})
                continue
            _, p1, kept = track(prev, grey, pts, return_mask=True)
            p0, gap, ids = ref_pts[kept], k - ref_k, ids[kept]
            rel_key, state, n_inl, scale = None, "ok", 0, float("nan")
            parallax = float(np.median(np.linalg.norm(p1 - p0, axis=1))) if len(p0) else 0.0
            can_wait = gap < cfg.max_key_gap and len(p1) >= cfg.min_tracks
            if len(p0) < cfg.min_inliers:
                state = "few_tracks"
            elif parallax < cfg.min_parallax_px:
                state = "wait_parallax" if can_wait else "no_parallax"
                if not can_wait and parallax < 0.1:
                    rel_key = np.eye(4)
                elif not can_wait:
                    rel_key, state = self._rotation_only(p0, p1, gap, last_rel, state)
            else:
                E, mask = cv2.findEssentialMat(p0, p1, self.K, cv2.USAC_ACCURATE, 0.999, cfg.ransac_threshold_px)
                if E is None or E.shape != (3, 3):
                    E, mask = cv2.findEssentialMat(p0, p1, self.K, cv2.RANSAC, 0.999, cfg.ransac_threshold_px)
                if E is None or E.shape != (3, 3):
                    rel_key, state = self._no_translation(p0, p1, gap, last_rel, can_wait, "no_essential")
                else:
                    n_inl, R, t, mask = cv2.recoverPose(E, p0, p1, self.K, mask=mask)
                    from_prior = False
                    if cfg.prior_turn_deg > 0 and n_inl >= cfg.min_inliers:
                        n_inl, R, t, mask, from_prior = self._check_against_forward(p0, p1, R, t, mask, n_inl)
                    if n_inl < cfg.min_inliers:  # no parallax (points beyond recoverPose's range), or no motion that fits
                        rel_key, state = self._no_translation(p0, p1, gap, last_rel, can_wait, "few_inliers")
                    elif can_wait and self._translation_parallax(p0, p1, R) < cfg.key_parallax_px:
                        state = "wait_parallax"
                    else:
                        self._raw = float("nan")
                        scale, state = self._scale(p0, p1, R, t, mask, gap, gt_poses, k, (region, ref_hp, hp), ids)
                        state = state + "_prior" if from_prior else state
                        T = np.eye(4)
                        T[:3, :3] = R
                        if np.isfinite(scale):
                            T[:3, 3] = t.ravel() * scale
                            rel_key = np.linalg.inv(T)
                        else:
                            rel_key = np.linalg.inv(T)
                            if not self._accepted:
                                T[:3, 3] = t.ravel()
                                unscaled.append((k, gap, np.linalg.inv(T), self._raw))
                            rel_key[:3, 3] = last_rel[:3, 3] * gap
            if state == "wait_parallax":
                poses.append(poses[-1] @ last_rel)
                turns.append(self._turn(p0, p1))
                prev, pts = grey, p1.astype(np.float32)
                ref_pts = p0
            else:
                if rel_key is None:
                    poses.append(poses[-1] @ last_rel)
                else:
                    last_rel = _root(rel_key, gap)
                    del poses[ref_k + 1 :]
                    key_turn = self._turn(p0, p1) if gap > 1 and all(r is not None for r in turns) else None
                    if key_turn is not None:
                        poses += [poses[ref_k] @ M for M in _in_between(rel_key, turns, key_turn)]
                    else:
                        for _ in range(gap):
                            poses.append(poses[-1] @ last_rel)
                turns = []
                if len(p1) < cfg.min_tracks:
                    new = detect_spread(grey, cfg.n_features, cfg.road_from)
                    p1, ids, next_id = np.concatenate([p1, new]), np.concatenate([ids, next_id + np.arange(len(new))]), next_id + len(new)
                prev, pts = grey, p1.astype(np.float32)
                ref_pts, ref_k, ref_hp = pts, k, hp
            log.append({"frame": k, "features": len(p0), "inliers": int(n_inl), "state": state, "scale": scale / gap, "time_s": time.perf_counter() - t0})
        if turns and all(r is not None for r in turns):  # the run ended waiting for parallax: its turns, constant velocity
            del poses[ref_k + 1 :]
            poses += [poses[ref_k] @ M for M in _in_between(np.linalg.matrix_power(last_rel, len(turns) + 1), turns)[:-1]]
        return _rescale_start(np.stack(poses), unscaled, self._accepted[:3]), log

    def _check_against_forward(self, p0, p1, R, t, mask, n_inl):
        """The essential matrix's motion, or forward motion refined on the tracks where the first turns
        sideways and the second explains nearly as many tracks. Tracks dominated by one plane (a facade
        beside a camera driving forward) fit two motions about equally well, the second translating along
        the plane's normal with a compensating rotation (the planar ambiguity of the five-point solution);
        RANSAC picks either, and a wrong pick turns the path by degrees in one frame. A car's camera looks
        the way the car goes, so of two motions that explain the tracks the forward one is the motion."""
        cfg = self.cfg
        ahead = np.array([0.0, 0.0, -1.0])  # x1 = R x0 + t: the scene comes towards the camera
        if cfg.flip_backward and _angle_deg(t.ravel(), ahead) > 90.0:
            t = -t  # the same essential matrix: cheirality decided on a few far or planar points
        if _angle_deg(t.ravel(), ahead) < cfg.prior_turn_deg:
            return n_inl, R, t, mask, False
        R2, t2 = refine_motion(p0, p1, self.K, np.eye(3), ahead, cfg.ransac_threshold_px)
        E2 = skew(t2) @ R2
        inl2 = sampson_px(p0, p1, self.K, E2) < cfg.ransac_threshold_px
        n1 = int((sampson_px(p0, p1, self.K, skew(t) @ R) < cfg.ransac_threshold_px).sum())
        if inl2.sum() < cfg.prior_support * n1:
            return n_inl, R, t, mask, False
        n2, R3, t3, mask2 = cv2.recoverPose(E2, p0, p1, self.K, mask=inl2.astype(np.uint8))
        if _angle_deg(t3.ravel(), ahead) < cfg.prior_turn_deg:
            return n2, R3, t3, mask2, True
        if cfg.flip_backward and _angle_deg(t2, ahead) < cfg.prior_turn_deg:  # cheirality on a few far points, as for t above
            return int(inl2.sum()), R2, t2.reshape(3, 1), inl2.astype(np.uint8).reshape(-1, 1), True
        return n_inl, R, t, mask, False  # the tracks put the scene behind the forward motion

    def _no_translation(self, p0, p1, gap, last_rel, can_wait, state):
        """A frame whose essential matrix failed (``state``): it waits for parallax where it can (``wait_parallax``,
        no motion yet), else takes the rotation its tracks show (:meth:`_rotation_only`)."""
        if can_wait and self.cfg.rotation_from_tracks:
            return None, "wait_parallax"
        return self._rotation_only(p0, p1, gap, last_rel, state)

    def _rotation_only(self, p0, p1, gap, last_rel, state):
        """A motion for a frame whose tracks show no translation: the rotation they show (:meth:`_turn`) with the
        constant-velocity translation, and the state ``rotation_only``; or none (the constant-velocity guess) and
        ``state`` where no rotation explains ``min_inliers`` tracks. Without it a handheld camera's fast turn on
        the spot kept the last frame's rotation."""
        turn = self._turn(p0, p1)
        if turn is None:
            return None, state
        rel = np.eye(4)
        rel[:3, :3], rel[:3, 3] = turn, last_rel[:3, 3] * gap
        return rel, "rotation_only"

    def _turn(self, p0, p1) -> np.ndarray | None:
        """The camera's rotation (camera-to-reference) from the reference frame to this one, from its tracks alone
        (:func:`.rotation.rotation_only`): a turn is seen in every frame, a translation only once it has parallax."""
        if not self.cfg.rotation_from_tracks or len(p0) < self.cfg.min_inliers:
            return None
        R, inl = rotation_only(p0, p1, self.K, self.cfg.rotation_threshold_px, self.rng)
        return R.T if inl.sum() >= self.cfg.min_inliers else None

    def _translation_parallax(self, p0, p1, R) -> float:
        """Median image motion left once the rotation ``R`` is undone: what the translation alone moved the tracks."""
        H = self.K @ R @ np.linalg.inv(self.K)
        q = cv2.perspectiveTransform(p0.reshape(-1, 1, 2).astype(np.float64), H).reshape(-1, 2)
        return float(np.median(np.linalg.norm(p1 - q, axis=1)))

    def _scale(self, p0, p1, R, t, mask, gap, gt_poses, k, road, ids):
        """Metres of the unit translation from frame ``k - gap`` to ``k``, from the camera height over the ground,
        gated per frame against the accepted history. ``road``: the road's region and the two frames' high-passed
        images (:mod:`.road`); ``ids``: the tracks' identities (ground none)."""
        cfg = self.cfg
        if cfg.scale_mode == "gt":
            if gt_poses is None:
                raise ValueError("--scale gt needs ground-truth poses")
            return float(np.linalg.norm((np.linalg.inv(gt_poses[k - gap]) @ gt_poses[k])[:3, 3])), "ok_gt_scale"
        if cfg.ground == "none":
            return self._relative_step(p0, p1, R, t, mask, ids, gap, k), "ok"
        if cfg.ground == "road":
            h = self._road_height(R, t, gap, k, *road)
        else:
            h = self._points_height(p0, p1, R, t, mask)
        if h is None or h <= 0:
            return self._fallback() * gap, "no_ground"
        s = cfg.camera_height / h / gap
        self._raw = s
        if not s < cfg.max_step_m:
            return self._fallback() * gap, "scale_implausible"
        if not self._plausible(s, k):
            self._rejected.append(s)
            self._rejected_k.append(k)
            need = cfg.regate_after if len(self._scales) >= 3 else 3
            recent = self._rejected[-need:]
            ref = float(np.median(recent))
            keep = [i for i, r in enumerate(recent) if ref / cfg.speed_gate < r < ref * cfg.speed_gate][-cfg.smooth :]
            if len(recent) < need or len(keep) < 3:
                return self._fallback() * gap, "scale_gated"
            self._scales, self._scale_k = [recent[i] for i in keep[:-1]], [self._rejected_k[-need:][i] for i in keep[:-1]]
            s, k = recent[keep[-1]], self._rejected_k[-need:][keep[-1]]
        self._rejected, self._rejected_k = [], []
        self._scales.append(s)
        self._scale_k.append(k)
        self._accepted = self._accepted + [s] if self._accepted else list(self._scales)  # the first: the scales that agreed
        return float(np.median(self._scales[-cfg.smooth :])) * gap, "ok"

    def _relative_step(self, p0, p1, R, t, mask, ids, gap, k) -> float:
        """Ground none: the length of this motion in the path's units (the first motion's step a frame is 1),
        from the tracks triangulated both by the last motion, which ended where this one starts, and by this one:
        the median ratio of their depths in the shared frame (monocular VO's relative scale; Nister et al. 2004).
        Without ``relative_min_tracks`` of them the last step a frame is kept."""
        inl = mask.ravel() > 0
        X = _triangulate(self.K, R, t, p0[inl], p1[inl])
        z0, z1, tid = X[:, 2], (X @ R.T + t.ravel())[:, 2], ids[inl]
        good = (z0 > 0) & (z1 > 0) & (z0 < 200.0)  # beyond 200 steps the depth is a guess (under 0.3 degrees of parallax)
        k_prev, prev_ids, prev_z = self._depths
        shared, i_prev, i_cur = np.intersect1d(prev_ids, tid[good], return_indices=True) if k_prev == k - gap else ([], [], [])
        if len(shared) >= self.cfg.relative_min_tracks:
            step = float(np.exp(np.median(np.log(prev_z[i_prev] / z0[good][i_cur]))))
        else:
            step = (float(np.median(self._scales[-3:])) if self._scales else 1.0) * gap
        self._scales.append(step / gap)
        self._scale_k.append(k)
        self._accepted.append(step / gap)
        self._depths = (k, tid[good], z1[good] * step)
        return step

    def _points_height(self, p0, p1, R, t, mask) -> float | None:
        """The camera's height over the ground in units of the step: a plane fitted to the triangulated tracks."""
        cfg = self.cfg
        inl = mask.ravel() > 0
        X = _triangulate(self.K, R, t, p0[inl], p1[inl])
        below = (X[:, 2] > 0) & (X[:, 1] > 0) & (p0[inl][:, 1] > cfg.road_from * 2 * self.K[1, 2])
        return fit_ground_height(X[below], self.rng, lowest_support=cfg.ground_support)

    def _road_height(self, R, t, gap, k, region, I0, I1) -> float | None:
        """The camera's height over the road in units of the step, from the road's pixels (:func:`road_step`), the
        road's normal the median of the recent motions' pitches (:func:`motion_pitch`): one frame's translation
        is off by a degree now and then, the camera's mounting and the road's slope change slowly."""
        cfg = self.cfg
        p = motion_pitch(R, t)
        if abs(p) < np.radians(10.0):
            self._pitches.append(p)
        if not self._pitches:
            return None
        pitch = float(np.median(self._pitches[-cfg.road_pitch_window :]))
        if self._ahead is None or (k, gap) not in self._plane_fits:
            fit = road_step(I0, I1, region, R, t, cfg.camera_height, pitch, cfg.max_step_m * gap)
        else:  # the second pass meets the first's frames and motions again: its plane fit is the first's
            fit = self._plane_fits[(k, gap)]
        if self._ahead is None:
            self._plane_fits[(k, gap)] = fit
        else:  # the road ahead of the reference frame, from the first pass's path; the road's pixels say which road they are on
            ahead = np.linalg.inv(self._ahead[k - gap]) @ self._ahead[k - gap :]
            depths = profile_depths(region, road_profile(ahead, cfg.camera_height, pitch))
            bent = road_step(I0, I1, region, R, t, cfg.camera_height, pitch, cfg.max_step_m * gap, depths)
            if bent is not None and (fit is None or not fit.contrast > bent.contrast):
                fit = bent
        return None if fit is None or fit.contrast < cfg.road_min_contrast else cfg.camera_height / fit.step

    def _plausible(self, s: float, k: int) -> bool:
        """Whether a per-frame step ``s`` is within ``speed_gate`` of the recent ones, widened by what ``max_accel``
        can change the speed since the last accepted one: a ratio alone would lock the speed near zero after a stop.
        Without three accepted ones nothing is plausible: the history starts, or restarts, from three that agree."""
        cfg = self.cfg
        if len(self._scales) < 3:
            return False
        ref = float(np.median(self._scales[-10:]))
        dv = cfg.max_accel * cfg.frame_dt**2 * (k - float(np.median(self._scale_k[-10:])))
        return min(ref / cfg.speed_gate, ref - dv) < s < max(ref * cfg.speed_gate, ref + dv)

    def _fallback(self):
        return float(np.median(self._scales[-3:])) if self._scales else float("nan")


def _in_between(rel_key: np.ndarray, turns: list[np.ndarray], key_turn: np.ndarray | None = None) -> list[np.ndarray]:
    """The motions from a reference frame to each of the ``len(turns) + 1`` frames up to the key frame whose
    motion is ``rel_key``: the rotation each frame's tracks show, the translation spread evenly. A camera that
    also translates biases a rotation fitted to its tracks in proportion to the translation; with ``key_turn``,
    the same fit at the key frame, that bias is taken out in proportion too, so the rotations end at the key's."""
    gap = len(turns) + 1
    bias = np.zeros(3) if key_turn is None else matrix_to_rotvec(key_turn.T @ rel_key[:3, :3])
    out = []
    for j, R in enumerate(turns, 1):
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = R @ rotvec_to_matrix(bias * j / gap), rel_key[:3, 3] * j / gap
        out.append(M)
    return out + [rel_key]


def _triangulate(K, R, t, p0, p1) -> np.ndarray:
    """Points (N, 3) in the first camera's frame, in units of the translation ``t`` (x1 = R x0 + t)."""
    P1 = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
    P2 = K @ np.hstack([R, t.reshape(3, 1)])
    Xh = cv2.triangulatePoints(P1, P2, p0.T.astype(np.float64), p1.T.astype(np.float64))
    return (Xh[:3] / Xh[3]).T


def _rescale_start(poses: np.ndarray, unscaled: list, first: list[float]) -> np.ndarray:
    """Poses with the motions found before any scale was accepted (``unscaled``: key frame, gap,
    the motion with a unit translation and the frame's own ungated step, NaN where the ground gave
    none) instead of the standstill they were written with: the history needs three scales that
    agree, and before them the camera moved too. Each takes its own step where that is below the
    median of the three that started the history (a start from rest is slower than what follows),
    else that median. Frames with no motion found at all (too few tracks, no essential matrix) keep
    the constant-velocity guess they got."""
    if not unscaled or not first:
        return poses
    cap = float(np.median(first))
    rel = np.linalg.inv(poses[:-1]) @ poses[1:]
    for k, gap, unit, own in unscaled:
        step = min(own, cap) if np.isfinite(own) and own > 0 else cap
        motion = unit.copy()
        motion[:3, 3] *= step * gap
        rel[k - gap : k] = _root(motion, gap)
    out = [poses[0]]
    for r in rel:
        out.append(out[-1] @ r)
    return np.stack(out)


def sampson_px(p0: np.ndarray, p1: np.ndarray, K: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Sampson distance of each correspondence to the epipolar geometry ``E`` (x1' E x0 = 0), in pixels."""
    Ki = np.linalg.inv(K)
    x0 = Ki @ np.vstack([p0.T, np.ones(len(p0))])
    x1 = Ki @ np.vstack([p1.T, np.ones(len(p1))])
    Ex0, Etx1 = E @ x0, E.T @ x1
    num = np.sum(x1 * Ex0, axis=0)
    den = Ex0[0] ** 2 + Ex0[1] ** 2 + Etx1[0] ** 2 + Etx1[1] ** 2
    return np.abs(num) / np.sqrt(den + 1e-300) * K[0, 0]


def refine_motion(p0, p1, K, R0, t0, threshold_px: float, iters: int = 20):
    """The relative motion (R, unit t; x1 = R x0 + t) nearest ``(R0, t0)`` that minimises the robust (Cauchy)
    Sampson error of the tracks: a local refinement, so it stays in the basin of the motion it starts from.
    ``t`` has ``t0``'s sign: the error does not see it, and the optimiser's path through a translation
    near zero left it forward on one machine and backward on another."""
    from scipy.optimize import least_squares

    def residual(x):
        t = x[3:] / (np.linalg.norm(x[3:]) + 1e-12)
        return sampson_px(p0, p1, K, skew(t) @ rotvec_to_matrix(x[:3]))

    x0 = np.concatenate([matrix_to_rotvec(R0), t0])
    x = least_squares(residual, x0, loss="cauchy", f_scale=threshold_px, max_nfev=iters * 8).x
    t = x[3:] / np.linalg.norm(x[3:])
    return rotvec_to_matrix(x[:3]), t if t @ t0 >= 0 else -t


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = float(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b) + 1e-12)
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def _root(rel: np.ndarray, n: int) -> np.ndarray:
    """The rigid motion that, repeated ``n`` times, gives ``rel``: one frame's share of a motion at constant velocity."""
    if n == 1:
        return rel
    from scipy.linalg import expm, logm

    return np.real(expm(np.real(logm(rel)) / n))
