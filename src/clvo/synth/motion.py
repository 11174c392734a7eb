"""Camera paths: a car (10 Hz), a walking helmet camera (30 Hz), or a replayed trajectory file.

A path holds the camera poses (camera-to-world, KITTI frames: x right, y down, z forward; frame 0
is the identity) and the centreline the world is built around: samples every 0.5 m with the
ground (or floor) height below them, so that roads and corridors follow the camera.
"""

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ..geometry.np_se3 import euler_matrix, homogeneous, rot_y

CAR_CAMERA_HEIGHT = 1.65
WALK_CAMERA_HEIGHT = 1.70
CENTRELINE_STEP = 0.5


@dataclass
class CameraPath:
    poses: np.ndarray  # (N, 4, 4) T_w_c
    stamps: np.ndarray  # (N,) seconds
    centre: np.ndarray  # (M, 3) centreline points on the ground (y = ground height, y down)
    tangent: np.ndarray  # (M, 3) unit direction of travel, horizontal
    kind: str  # "car", "walk" or "replay"
    occluder: np.ndarray | None = None  # (N,) bool: the hand blob is in view (walk)

    def __len__(self) -> int:
        return len(self.poses)


def _smooth_noise(rng, n: int, sigma_frames: float, std: float) -> np.ndarray:
    """Gaussian-smoothed white noise with standard deviation ``std`` (in expectation)."""
    pad = 4 * int(sigma_frames + 1)
    x = gaussian_filter1d(rng.normal(size=n + 2 * pad), sigma_frames)[pad : pad + n]
    return x * np.sqrt(2 * np.sqrt(np.pi) * sigma_frames) * std


def _curvature_profile(rng, total_length: float, ds: float, turn_radius: tuple[float, float], straight: tuple[float, float], curve_amp: float):
    """Curvature along arc length: straights with gentle curves, then 90-degree turns."""
    kappa, is_turn, covered = [], [], 0.0
    while covered < total_length:
        L = rng.uniform(*straight)
        s = np.arange(0, L, ds)
        wavelength = rng.uniform(80, 250)
        kappa.append(curve_amp * rng.uniform(-1, 1) * np.sin(2 * np.pi * s / wavelength))
        is_turn.append(np.zeros(len(s), bool))
        R = rng.uniform(*turn_radius)
        arc = np.arange(0, np.pi / 2 * R, ds)
        kappa.append(np.full(len(arc), rng.choice([-1.0, 1.0]) / R))
        is_turn.append(np.ones(len(arc), bool))
        covered += L + np.pi / 2 * R
    return np.concatenate(kappa), np.concatenate(is_turn)


def _bend_profile(rng, total_length: float, ds: float, radius: tuple[float, float], lateral_accel: tuple[float, float]):
    """Curvature along arc length of a country road or a motorway junction: straights, then bends
    of 20-200 degrees at radii drawn log-uniformly from ``radius``; and each bend's speed limit
    sqrt(a R) at a lateral acceleration ``a`` drawn from ``lateral_accel`` (drivers take a 20 m
    ramp at 7-10 m/s, a 150 m bend at 15-25)."""
    kappa, v_limit, covered = [], [], 0.0
    while covered < total_length:
        L = rng.uniform(20.0, 150.0)
        kappa.append(np.zeros(int(L / ds)))
        v_limit.append(np.full(len(kappa[-1]), np.inf))
        R = float(np.exp(rng.uniform(*np.log(radius))))
        arc = np.arange(0, np.radians(rng.uniform(20.0, 200.0)) * R, ds)
        kappa.append(np.full(len(arc), rng.choice([-1.0, 1.0]) / R))
        v_limit.append(np.full(len(arc), np.sqrt(rng.uniform(*lateral_accel) * R)))
        covered += L + len(arc) * ds
    return np.concatenate(kappa), np.concatenate(v_limit)


def _integrate_plane_path(kappa: np.ndarray, ds: float) -> tuple[np.ndarray, np.ndarray]:
    """Heading and (x, z) positions from curvature, starting at the origin looking along +z."""
    heading = np.concatenate([[0.0], np.cumsum(kappa[:-1] * ds)])
    x = np.concatenate([[0.0], np.cumsum(np.sin(heading[:-1]) * ds)])
    z = np.concatenate([[0.0], np.cumsum(np.cos(heading[:-1]) * ds)])
    return heading, np.stack([x, z], 1)


def _speed_profile(v_max: np.ndarray, ds: float, accel: float, decel: float) -> np.ndarray:
    """Fastest speed along s within v_max, reachable with bounded acceleration and braking.

    v(i)^2 <= min_j (v_max(j)^2 + 2 a ds |i - j|) over j before i (accelerating) and after i
    (braking): two running minima.
    """
    i = np.arange(len(v_max)) * ds
    v2 = v_max**2
    fwd = 2 * accel * i + np.minimum.accumulate(v2 - 2 * accel * i)
    bwd = -2 * decel * i + np.minimum.accumulate((v2 + 2 * decel * i)[::-1])[::-1]
    return np.sqrt(np.maximum(np.minimum(v2, np.minimum(fwd, bwd)), 0.0))


def _time_along(v: np.ndarray, ds: float, stops: dict[int, float]) -> np.ndarray:
    """Time at each arc-length sample, with a dwell of ``stops[i]`` seconds after sample i."""
    dt = 2 * ds / np.maximum(v[:-1] + v[1:], 1e-6)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    for i, dwell in stops.items():
        t[i + 1 :] += dwell
    return t


def _sample_frames(t_of_s: np.ndarray, s: np.ndarray, stops: dict[int, float], fps: float, n: int) -> np.ndarray:
    """Arc length at each frame time; s stays put during a dwell."""
    stop_idx = np.array(sorted(stops), dtype=int)
    t_pts = np.insert(t_of_s, stop_idx + 1, t_of_s[stop_idx] + np.array([stops[i] for i in stop_idx]))
    s_pts = np.insert(s, stop_idx + 1, s[stop_idx])
    return np.interp(np.arange(n) / fps, t_pts, s_pts)


def _centreline(xz: np.ndarray, heading: np.ndarray, ground_y: np.ndarray, s: np.ndarray, s_end: float, margin: float = 60.0):
    sel = s <= s_end + margin
    step = max(1, int(round(CENTRELINE_STEP / (s[1] - s[0]))))
    idx = np.flatnonzero(sel)[::step]
    centre = np.stack([xz[idx, 0], ground_y[idx], xz[idx, 1]], 1)
    tangent = np.stack([np.sin(heading[idx]), np.zeros(len(idx)), np.cos(heading[idx])], 1)
    return centre, tangent


def car_path(n_frames: int, seed: int = 0, fps: float = 10.0, max_speed: float = 15.0, camera_height: float = CAR_CAMERA_HEIGHT,
             bends: bool = False) -> CameraPath:
    """A car driving at 0-15 m/s: smooth acceleration, stops at junctions, gentle curves and
    90-degree turns, the camera ``camera_height`` above a flat road, with pitch and roll jolts of a
    few tenths of a degree and a few millimetres of bounce. With ``bends`` (``--motion
    car-bends``), country roads and motorway ramps instead: no junctions, bends taken as fast as
    their radius allows, so that a camera yaws quickly at speed (in town a sharp turn is always slow)."""
    rng = np.random.default_rng(seed)
    ds = 0.05
    length = n_frames / fps * max_speed + 100
    if bends:
        kappa, v_limit = _bend_profile(rng, length, ds, (15.0, 250.0), (2.0, 5.0))
    else:
        kappa, is_turn = _curvature_profile(rng, length, ds, (10.0, 20.0), (60.0, 250.0), 1 / 400)
    heading, xz = _integrate_plane_path(kappa, ds)
    s = np.arange(len(kappa)) * ds
    cruise = np.repeat(rng.uniform(0.55, 1.0, len(s) // 2000 + 1) * max_speed, 2000)[: len(s)]
    if bends:
        v_max, stops = np.minimum(cruise, v_limit), {}
    else:
        v_max = np.where(is_turn, np.minimum(cruise, rng.uniform(4.0, 6.0)), cruise)
        # Stop before some of the turns (junctions), and leave from rest at frame 0.
        turn_starts = np.flatnonzero(np.diff(is_turn.astype(int)) == 1)
        stops = {int(i): float(rng.uniform(1.0, 4.0)) for i in turn_starts if rng.random() < 0.4}
    v_max[list(stops)] = 0.0
    v_max[0] = 0.0
    v = _speed_profile(v_max, ds, accel=1.5, decel=2.5)
    t_of_s = _time_along(v, ds, stops)
    s_frames = _sample_frames(t_of_s, s, stops, fps, n_frames)

    yaw = np.interp(s_frames, s, heading)
    x = np.interp(s_frames, s, xz[:, 0])
    z = np.interp(s_frames, s, xz[:, 1])
    speed = np.gradient(s_frames) * fps
    accel = np.gradient(speed) * fps
    pitch = _smooth_noise(rng, n_frames, 2.0, np.radians(0.25)) - np.radians(0.3) * np.tanh(accel / 3)
    roll = _smooth_noise(rng, n_frames, 2.0, np.radians(0.2))
    bounce = _smooth_noise(rng, n_frames, 1.5, 0.004)
    pitch -= pitch[0]
    roll -= roll[0]
    bounce -= bounce[0]
    R = rot_y(yaw) @ euler_matrix("xz", np.stack([pitch, roll], 1))
    poses = homogeneous(R, np.stack([x, bounce, z], 1))
    centre, tangent = _centreline(xz, heading, np.full(len(s), camera_height), s, s_frames[-1])
    return CameraPath(poses, np.arange(n_frames) / fps, centre, tangent, "car")


def walk_path(n_frames: int, seed: int = 0, fps: float = 30.0, speed: float = 1.4, camera_height: float = WALK_CAMERA_HEIGHT) -> CameraPath:
    """A helmet camera walking corridors at about 1.4 m/s with 90-degree turns, a head bob, the
    sweeping yaw zig-zag of an inspection walk, pauses, and an occasional hand in view."""
    rng = np.random.default_rng(seed)
    ds = 0.02
    length = n_frames / fps * speed + 30
    kappa, is_turn = _curvature_profile(rng, length, ds, (1.5, 2.5), (8.0, 25.0), 1 / 200)
    heading, xz = _integrate_plane_path(kappa, ds)
    s = np.arange(len(kappa)) * ds
    v_max = np.where(is_turn, 0.8 * speed, speed)
    v_max[0] = 0.0
    v = _speed_profile(v_max, ds, accel=0.8, decel=1.0)
    t_of_s = _time_along(v, ds, {})
    s_frames = _sample_frames(t_of_s, s, {}, fps, n_frames)

    t = np.arange(n_frames) / fps
    walking = np.clip(np.gradient(s_frames) * fps / speed, 0, 1)
    step_hz = 1.8
    sweep = np.radians(rng.uniform(20, 30)) * np.sin(2 * np.pi * rng.uniform(0.3, 0.5) * t) * walking
    yaw = np.interp(s_frames, s, heading) + sweep
    bob = 0.025 * np.sin(2 * np.pi * step_hz * t) * walking
    sway = 0.02 * np.sin(np.pi * step_hz * t) * walking
    pitch = np.radians(4.0) * np.sin(2 * np.pi * 0.2 * t) + _smooth_noise(rng, n_frames, 3.0, np.radians(0.8))
    roll = _smooth_noise(rng, n_frames, 3.0, np.radians(0.6))
    base_yaw = np.interp(s_frames, s, heading)
    x = np.interp(s_frames, s, xz[:, 0]) + sway * np.cos(base_yaw)
    z = np.interp(s_frames, s, xz[:, 1]) - sway * np.sin(base_yaw)
    yaw -= yaw[0]
    pitch -= pitch[0]
    roll -= roll[0]
    bob -= bob[0]
    R = rot_y(yaw) @ euler_matrix("xz", np.stack([pitch, roll], 1))
    poses = homogeneous(R, np.stack([x - x[0], bob, z - z[0]], 1))
    # Start at the origin: rotate the centreline with the initial yaw offset removed.
    xz_shift = xz - np.array([x[0], z[0]])
    centre, tangent = _centreline(xz_shift, heading, np.full(len(s), camera_height), s, s_frames[-1], margin=10.0)
    occluder = np.zeros(n_frames, bool)
    k = int(rng.integers(fps, 3 * fps))
    while k < n_frames:
        occluder[k : k + int(rng.uniform(0.5, 1.5) * fps)] = True
        k += int(rng.uniform(3, 8) * fps)
    return CameraPath(poses, t, centre, tangent, "walk", occluder)


def horizontal_arc_length(points: np.ndarray) -> np.ndarray:
    """(N,) distance along the points (N, 3) on the ground plane (x, z), from 0 at the first."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points[:, [0, 2]], axis=0), axis=1))])


def replay_path(poses: np.ndarray, fps: float = 10.0, camera_height: float = CAR_CAMERA_HEIGHT) -> CameraPath:
    """Follow a real trajectory (e.g. KITTI ``poses/05.txt``): the camera poses are the file's, and
    the road is laid ``camera_height`` below the smoothed camera path."""
    poses = np.asarray(poses, dtype=np.float64)
    pos = poses[:, :3, 3]
    s_frames = horizontal_arc_length(pos)
    keep = np.concatenate([[True], np.diff(s_frames) > 1e-3])
    s_k, p_k = s_frames[keep], pos[keep]
    s = np.arange(0.0, s_k[-1] + 1e-9, CENTRELINE_STEP)
    if len(s) < 2:
        raise ValueError("the trajectory moves less than a metre: nothing to build a road along")
    xyz = np.stack([np.interp(s, s_k, p_k[:, i]) for i in range(3)], 1)
    xyz = gaussian_filter1d(xyz, sigma=4.0, axis=0, mode="nearest")
    d = np.gradient(xyz[:, [0, 2]], axis=0)
    heading = np.arctan2(d[:, 0], d[:, 1])
    centre = xyz.copy()
    centre[:, 1] += camera_height
    tangent = np.stack([np.sin(heading), np.zeros(len(s)), np.cos(heading)], 1)
    return CameraPath(poses, np.arange(len(poses)) / fps, centre, tangent, "replay")


MAX_ROAD_GRADE = 0.3  # the steepest public streets climb about 0.35 m a metre; a replay steeper than this follows no road


def steepest_grade(path: CameraPath, window_m: float = 5.0) -> tuple[float, int, int]:
    """The steepest climb or descent of a path's road (metres of height a metre of length, over
    ``window_m`` of it) and the first and last frame on that stretch. A replayed trajectory's road
    follows its heights, so a ground truth whose height drifts (KITTI 08's climbs 0.18 m a frame over
    its first 100 frames, also while the car stands) renders a ramp no car could drive."""
    w = max(1, int(round(window_m / CENTRELINE_STEP)))
    s = np.arange(len(path.centre)) * CENTRELINE_STEP
    if len(s) <= w:
        return 0.0, 0, len(path) - 1
    grade = np.abs(path.centre[w:, 1] - path.centre[:-w, 1]) / (s[w:] - s[:-w])
    i = int(np.argmax(grade))
    s_frames = horizontal_arc_length(path.poses[:, :3, 3])
    on = np.flatnonzero((s_frames >= s[i]) & (s_frames <= s[i + w]))
    first, last = (int(on[0]), int(on[-1])) if len(on) else (int(np.searchsorted(s_frames, s[i])),) * 2
    return float(grade[i]), first, min(last, len(path) - 1)


def jitter_path(n_frames: int, seed: int = 0, base: str = "car", rotation_deg: float = 2.0, lateral: float = 0.3, vertical: float = 0.1,
                gaps: tuple[int, ...] = (1, 2, 3), gap_p: tuple[float, ...] = (0.5, 0.3, 0.2)) -> CameraPath:
    """Flow training paths (FlowNet learnt flow from random motion of rendered scenes): a car or
    walk path visited with random frame gaps, each frame moved by its own random 6-DoF offset
    (rotations of ``rotation_deg`` standard deviation about every axis, ``lateral`` and
    ``vertical`` metres of translation, each frame's scaled by its own factor u^2, u uniform in
    [0, 1], so that small motions stay common), so that consecutive frames differ by flows of
    every direction and length. The offsets are independent per frame and centred on the path, so the
    camera stays in the street or corridor the world is built around."""
    rng = np.random.default_rng([seed, 7])
    steps = rng.choice(np.asarray(gaps), size=max(n_frames - 1, 0), p=np.asarray(gap_p))
    idx = np.concatenate([[0], np.cumsum(steps)]).astype(int)
    make = car_path if base == "car" else walk_path
    path = make(int(idx[-1]) + 1, seed=seed)
    if base == "walk":
        path.occluder = path.occluder[idx]
    scale = rng.uniform(0.0, 1.0, (n_frames, 1)) ** 2
    rot = euler_matrix("xyz", scale * rng.normal(0.0, np.radians(rotation_deg), (n_frames, 3)))
    rot[0] = np.eye(3)
    offset = scale * np.stack([rng.normal(0.0, lateral, n_frames), rng.normal(0.0, vertical, n_frames), np.zeros(n_frames)], 1)
    offset[0] = 0.0
    poses = path.poses[idx].copy()
    poses[:, :3, 3] += np.einsum("nij,nj->ni", poses[:, :3, :3], offset)
    poses[:, :3, :3] = poses[:, :3, :3] @ rot
    return CameraPath(poses, path.stamps[idx], path.centre, path.tangent, f"{base}-jitter", path.occluder)
