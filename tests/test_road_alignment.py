"""The road's homography aligned on its pixels (``clvo adapt``'s ``road_align``): it finds the
motion a plane's texture went through where the flow it starts from reads it short, and on a
rendered street its road correspondences are nearer the true flow than DIS's."""

import numpy as np
import pytest
import torch

from clvo.adaptation.road_alignment import road_homography


def apply_homography(H: np.ndarray, points: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.perspectiveTransform(points[:, None].astype(np.float64), H)[:, 0]


def _texture(h: int, w: int, seed: int = 0) -> np.ndarray:
    import cv2

    rng = np.random.default_rng(seed)
    noise = sum(cv2.resize(rng.random((h // s, w // s)), (w, h), interpolation=cv2.INTER_CUBIC) * s for s in (2, 4, 8, 16))
    return np.clip(255 * (noise - noise.min()) / np.ptp(noise), 0, 255).astype(np.uint8)


def test_road_homography_finds_the_true_motion_from_a_short_start():
    import cv2

    h, w = 128, 384
    a = _texture(h, w)
    # a plane seen from a camera moving forward: points below the horizon (row 40) spread out from it
    H_true = np.array([[1.06, 0.0, -0.06 * 191.5], [0.0, 1.06, -0.06 * 40.0], [0.0, 0.0, 1.0]])
    b = cv2.warpPerspective(a, H_true, (w, h), flags=cv2.INTER_LINEAR)  # b(H x) = a(x)
    v, u = np.mgrid[70:h - 4, 100:284]
    p1 = np.stack([u.ravel(), v.ravel()], 1).astype(np.float64)
    true = apply_homography(H_true, p1)
    short = p1 + 0.85 * (true - p1)  # the flow it starts from: 15 % short, as dense flow on a road can be
    road = np.zeros((h, w), bool)
    road[70:h - 4, 100:284] = True
    H = road_homography(a, b, p1, short, road)
    assert H is not None
    err = np.linalg.norm(apply_homography(H, p1) - true, axis=1)
    assert err.mean() < 0.15 and err.mean() < 0.25 * np.linalg.norm(short - true, axis=1).mean()
    assert road_homography(a, b, p1[:5], short[:5], road) is None  # too few correspondences to start from


def _road_ratio(c, flow_dir, pairs) -> float:
    """The median over ``pairs`` of the median road correspondence's flow projected on the true
    flow (1 = the road's true motion), in the model's pixels (64x192; the flow is at 128x384)."""
    from clvo.training.flow_pairs import read_kitti_flow

    ratios = []
    for k in pairs:
        gt = torch.from_numpy(read_kitti_flow(flow_dir / f"{k:06d}.png")[0])
        keep = c.rw[k] > 0
        p1, p2 = c.r1[k][keep], c.r2[k][keep]
        at = gt[((p1[:, 1] + 0.5) * 2 - 0.5).round().long().clamp(0, 127), ((p1[:, 0] + 0.5) * 2 - 0.5).round().long().clamp(0, 383)] / 2
        ratios.append(float((((p2 - p1) * at).sum(1) / (at * at).sum(1).clamp_min(1e-6)).median()))
    return float(np.median(ratios))


@pytest.mark.parametrize("look_seed", [1, 2])
def test_road_align_reads_the_road_of_a_render_at_its_true_motion_where_dis_reads_it_short(tmp_path, look_seed):
    """A car at 1.2 m a frame, yawing half a degree a frame, under two randomized looks: DIS's road
    correspondences read 0.93 and 0.89 of the true motion when this was written, the aligned ones
    1.005 and 1.010 (two other looks: 0.74 and 0.85 against 0.955 and 0.969)."""
    from clvo.adaptation.adapt import correspondences, load_frames
    from clvo.adaptation.config import config_from_overrides
    from clvo.io import write_kitti_poses
    from clvo.recordings.readers import read_kitti
    from clvo.synth import SynthConfig, generate_dataset

    from .helpers import tiny_checkpoint

    n = 16
    yaw = np.radians(0.5) * np.arange(n)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 0, 0] = T[:, 2, 2] = np.cos(yaw)
    T[:, 0, 2], T[:, 2, 0], T[:, 2, 3] = np.sin(yaw), -np.sin(yaw), 1.2 * np.arange(n)
    write_kitti_poses(tmp_path / "path.txt", T)
    cfg = SynthConfig(sequences=["00"], frames=n, height=128, width=384, motion=f"replay:{tmp_path / 'path.txt'}", flow=True, seed=look_seed,
                      look="randomized")
    generate_dataset(tmp_path / "r", cfg, progress=False)
    rec = read_kitti(tmp_path / "r", "00", "auto")
    ck = tiny_checkpoint(tmp_path / "tiny.ckpt", cache_dir=tmp_path / "cache")
    ratio = {}
    for align in (False, True):
        ac = config_from_overrides([f"road_align={str(align).lower()}"])
        d = load_frames(ck, rec, ac)
        c = correspondences(d["model"], d["frames"], d["normalizer"], d["K"], ac, d["fine"])
        assert (c.road_aligned is None) != align and (not align or c.road_aligned > 0.9)
        ratio[align] = _road_ratio(c, tmp_path / "r" / "sequences" / "00" / "flow", range(n - 1))
    assert abs(ratio[True] - 1) < 0.04 and abs(ratio[True] - 1) < 0.5 * abs(ratio[False] - 1), ratio


@pytest.mark.parametrize("pitch_deg", [-2.0, 0.0, 1.5])
def test_travel_pitch_is_the_cameras_pitch_over_the_road_it_drives_along(pitch_deg):
    """A camera pitched down by ``pitch_deg`` (positive looks down), driving straight along a road
    with points on it and beside it: the elevation of travel in the camera gives the pitch back;
    pairs that stand still are left out."""
    from clvo.adaptation.config import AdaptConfig
    from clvo.adaptation.road_alignment import travel_pitch

    rng = np.random.default_rng(0)
    K = np.array([[120.0, 0.0, 95.5], [0.0, 120.0, 31.5], [0.0, 0.0, 1.0]])
    p = np.radians(pitch_deg)
    mount = np.array([[1, 0, 0], [0, np.cos(p), np.sin(p)], [0, -np.sin(p), np.cos(p)]])  # columns: the camera's axes in the car's (y down)
    world = np.concatenate([np.stack([rng.uniform(-6, 6, 400), np.full(400, 1.65), rng.uniform(3, 25, 400)], 1),  # road
                            np.stack([rng.choice([-8, 8], 400), rng.uniform(-4, 1.6, 400), rng.uniform(3, 25, 400)], 1)])  # facades
    p1s, p2s = [], []
    for step in (1.2, 1.2, 0.0, 1.2, 1.2, 1.2, 1.2, 1.2, 1.2):
        X1 = world @ mount  # the car at the origin: camera coordinates (rows of mount^T applied)
        X2 = (world - [0.0, 0.0, step]) @ mount
        keep = (X1[:, 2] > 1) & (X2[:, 2] > 1)
        proj = lambda X: (X @ K.T)[:, :2] / X[:, 2:]
        p1s.append(proj(X1[keep])[:500] + rng.normal(0, 0.02, (500, 2)))
        p2s.append(proj(X2[keep])[:500] + rng.normal(0, 0.02, (500, 2)))
    got = travel_pitch(np.stack(p1s), np.stack(p2s), np.ones((9, 500)), K)
    assert np.degrees(got) == pytest.approx(pitch_deg, abs=0.25)
    assert travel_pitch(np.stack(p1s[2:3]), np.stack(p2s[2:3]), np.ones((1, 500)), K) is None  # a stop has no direction
    with pytest.raises(ValueError, match="road_tilt"):
        AdaptConfig(road_tilt="sideways")
    with pytest.raises(ValueError, match="fit_tilt"):
        AdaptConfig(road_tilt="travel", fit_tilt=True)
