"""Classical baselines: bounded errors on rendered sequences with exact poses, and on real KITTI."""

import csv
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.baselines import MonoVO, StereoVO
from clvo.baselines.mono import MonoConfig
from clvo.cli.main import main
from clvo.evaluation import ate
from clvo.io import read_kitti_poses
from clvo.synth import SynthConfig
from clvo.synth.generate import SequenceRenderer

from .conftest import shared

pytestmark = pytest.mark.xdist_group("baselines")  # one worker builds the module's fixture, not both


@pytest.fixture(scope="module")
def rendered():
    """A car driving 140 frames at 192x640 with the right camera, photometric effects on."""
    seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=140, height=192, width=640, seed=5), 0, 140, Path("unused"))
    right = np.eye(4)
    right[0, 3] = seq.camera.baseline
    grey = lambda rgb, k: cv2.cvtColor(seq.photo.apply(rgb, k), cv2.COLOR_RGB2GRAY)
    left = [grey(seq.renderer.render(T)[0], k) for k, T in enumerate(seq.path.poses)]
    rightv = [grey(seq.renderer.render(T @ right)[0], k) for k, T in enumerate(seq.path.poses)]
    return seq, left, rightv


def per_frame(gt, est):
    rg, re = np.linalg.inv(gt[:-1]) @ gt[1:], np.linalg.inv(est[:-1]) @ est[1:]
    rot = np.degrees(Rotation.from_matrix(np.swapaxes(re[:, :3, :3], 1, 2) @ rg[:, :3, :3]).magnitude())
    return rot, np.linalg.norm(rg[:, :3, 3], axis=1), np.linalg.norm(re[:, :3, 3], axis=1), np.linalg.norm(re[:, :3, 3] - rg[:, :3, 3], axis=1)


def test_mono_rotation_and_camera_height_scale_on_exact_poses(rendered):
    seq, left, _ = rendered
    est, log = MonoVO(seq.camera.K).run(left)
    rot, step_gt, step_est, _ = per_frame(seq.path.poses, est)
    moving = step_gt > 0.5
    assert moving.sum() > 50
    assert np.median(rot[moving]) < 0.05  # degrees per frame
    ratio = np.median(step_est[moving] / step_gt[moving])
    assert 0.85 < ratio < 1.15, ratio  # scale from the 1.65 m camera height, no ground truth
    assert {r["state"] for r in log} >= {"init", "ok"}


def test_stereo_translation_error_is_small(rendered):
    seq, left, right = rendered
    est, log = StereoVO(seq.camera.K, seq.camera.baseline).run(zip(left, right))
    _, step_gt, _, trans_err = per_frame(seq.path.poses, est)
    moving = step_gt > 0.5
    assert np.median(trans_err[moving] / step_gt[moving]) < 0.02
    path = step_gt.sum()
    assert ate(seq.path.poses, est, "none")[0] < 0.01 * path


def test_mono_survives_bad_frames(rendered):
    seq, left, _ = rendered
    frames = list(left[:60])
    frames[40] = np.zeros_like(frames[40])
    frames[41] = np.zeros_like(frames[41])
    est, log = MonoVO(seq.camera.K).run(frames)
    assert len(est) == 60 and np.isfinite(est).all()
    assert log[40]["state"] != "ok" and log[41]["state"] != "ok"
    from clvo.baselines.mono import _root

    k0, k1 = [k for k in range(40) if log[k]["state"] != "wait_parallax"][-2:]  # the last motion found, over k1 - k0 frames
    rel = np.linalg.inv(est[39]) @ est[40]
    np.testing.assert_allclose(rel, _root(np.linalg.inv(est[k0]) @ est[k1], k1 - k0), atol=1e-9)  # constant-velocity guess


@pytest.mark.parametrize("seq, max_ate, scale_range", [("06", 0.3, (0.85, 1.18)), ("01", 0.6, (0.85, 1.18))])
def test_mono_on_real_kitti(tmp_path, seq, max_ate, scale_range):
    """Real frames (../shared/data/kitti_mini, 51 each): 06 a town loop, 01 a highway; the path
    length within the real-images issue's 0.85-1.18 of the ground truth's. Measured with the scale read
    off the road's pixels: ATE 0.101 and 0.329 m, path ratios 1.026 and 1.041 (with a plane fitted to
    triangulated tracks: 0.458 and 0.690 m, 1.001 and 0.885, which the bounds of 0.6 and 1.0 m were
    set for). The first steps, before three scales agree, move at their own step, capped by those three."""
    root = shared("kitti_mini")
    assert main(["baseline", "mono", "--data", str(root), "--sequences", seq, "--out", str(tmp_path)]) == 0
    gt = read_kitti_poses(root / "poses" / f"{seq}.txt").poses
    est = read_kitti_poses(tmp_path / f"{seq}.txt").poses
    assert ate(gt, est, "sim3")[0] < max_ate
    ratio = np.linalg.norm(np.diff(est[:, :3, 3], axis=0), axis=1).sum() / np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1).sum()
    assert scale_range[0] < ratio < scale_range[1], ratio
    first = np.linalg.norm(np.diff(est[:3, :3, 3], axis=0), axis=1) / np.linalg.norm(np.diff(gt[:3, :3, 3], axis=0), axis=1)
    assert ((0.7 < first) & (first < 1.3)).all(), first
    rows = list(csv.DictReader(open(tmp_path / f"{seq}_log.csv")))
    assert len(rows) == 51 and set(rows[0]) == {"frame", "features", "inliers", "state", "scale", "time_s"}


class CountingFrames:
    """Frames that can be read again, counting how often they are."""

    def __init__(self, frames):
        self.frames, self.reads = frames, 0

    def __iter__(self):
        self.reads += 1
        return iter(self.frames)


def test_mono_reads_the_road_ahead_in_a_second_pass_where_the_frames_can_be_read_again(rendered):
    """A second pass takes the road ahead from the first pass's path; frames given as an iterator are
    read once and get the road's plane, exactly as with ``road_ahead`` off."""
    seq, left, _ = rendered
    frames = CountingFrames(left[:50])
    twice, _ = MonoVO(seq.camera.K).run(frames)
    assert frames.reads == 2
    once, _ = MonoVO(seq.camera.K).run(iter(left[:50]))
    plane, _ = MonoVO(seq.camera.K, MonoConfig(road_ahead=False)).run(CountingFrames(left[:50]))
    np.testing.assert_array_equal(once, plane)
    _, step_gt, step_twice, _ = per_frame(seq.path.poses[:50], twice)
    moving = step_gt > 0.5
    assert 0.9 < np.median(step_twice[moving] / step_gt[moving]) < 1.1  # a flat world: the path's road is the plane


def test_stereo_without_a_right_camera_is_a_clear_error(tmp_path, capsys):
    root = shared("kitti_mini")
    assert main(["baseline", "stereo", "--data", str(root), "--sequences", "06", "--out", str(tmp_path)]) == 2
    assert "stereo needs image_1/" in capsys.readouterr().err


def test_orb_vocabulary_is_in_dbow2_text_layout(rendered, tmp_path):
    """The layout DBoW2's loadFromTextFile reads: header 'k L scoring weighting', then
    'parent is_leaf 32 bytes weight' per node, parents before children, no trailing newline."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks" / "peers"))
    from orb_vocabulary import build, write

    _, left, _ = rendered
    orb = cv2.ORB_create(nfeatures=500)
    desc = [orb.detectAndCompute(img, None)[1] for img in left[::20]]
    nodes = build(desc, k=10, levels=3)
    write(nodes, tmp_path / "voc.txt", 10, 3)
    text = (tmp_path / "voc.txt").read_text()
    assert not text.endswith("\n")
    lines = text.split("\n")
    assert lines[0] == "10 3 0 0"
    leaves = 0
    for nid, line in enumerate(lines[1:], start=1):
        f = line.split()
        assert len(f) == 35
        parent, leaf, weight = int(f[0]), int(f[1]), float(f[-1])
        assert 0 <= parent < nid and all(0 <= int(b) <= 255 for b in f[2:34])
        if leaf:
            leaves += 1
            assert weight > 0
    assert leaves > 100 and len(lines) - 1 == len(nodes)


def test_mono_scale_through_a_slow_start_in_a_turn(tmp_path):
    """KITTI 07's first 70 poses: from 0.09 m a frame, turning up to 3.5 degrees a frame, to 0.85 m. A frame-to-frame
    essential matrix there cannot separate translation from rotation, its ground fits seeded the gate with wrong scales
    and the run's speed was off by 2-3x for tens of frames; the reference frame now waits for translation parallax."""
    poses = tmp_path / "07.txt"
    poses.write_text("".join(shared("kitti_poses", "07.txt").read_text().splitlines(keepends=True)[:70]))
    cfg = SynthConfig(sequences=["00"], frames=70, height=192, width=640, seed=0, motion=f"replay:{poses}")
    seq = SequenceRenderer(cfg, 0, 70, Path("unused"))
    left = [cv2.cvtColor(seq.photo.apply(seq.renderer.render(T)[0], k), cv2.COLOR_RGB2GRAY) for k, T in enumerate(seq.path.poses)]
    est, _ = MonoVO(seq.camera.K).run(left)
    _, step_gt, step_est, _ = per_frame(seq.path.poses, est)
    ratio = step_est[10:].sum() / step_gt[10:].sum()
    assert 0.7 < ratio < 1.3, ratio
    assert ate(seq.path.poses, est, "sim3")[0] < 1.0


def test_ground_fit_takes_the_lowest_of_the_well_supported_planes():
    """Kerbs, pavements and car sills are planes too, a few tenths of a metre above the road, and on
    rendered streets they often hold more tracked points than the road: the most-supported plane then
    puts the camera too low and the mono scale too high. The road is the lowest of the planes with
    nearly the best support. (A tight tolerance here, so that no tilted plane mixes the two.)"""
    from clvo.baselines.mono import fit_ground_height

    for seed in range(4):
        rng = np.random.default_rng(seed)

        def plane(n, height, x0, x1):
            return np.stack([rng.uniform(x0, x1, n), np.full(n, height) + rng.normal(0, 0.002, n), rng.uniform(5, 25, n)], axis=1)

        X = np.concatenate([plane(100, 1.65, -3, 3), plane(106, 1.45, 3.5, 6)])  # road, and a pavement with 6 % more points
        fit = lambda support: fit_ground_height(X, np.random.default_rng(seed), iters=400, tol=0.005, lowest_support=support)
        assert fit(0.9) == pytest.approx(1.65, abs=0.01)
        assert fit(1.0) == pytest.approx(1.45, abs=0.01)  # the most-supported plane alone: the pavement


def _two_views(X: np.ndarray, R: np.ndarray, t: np.ndarray, K: np.ndarray, noise: float, seed: int):
    """Pixel tracks of camera-frame points ``X`` seen before and after the motion x1 = R x0 + t."""
    rng = np.random.default_rng(seed)
    proj = lambda P: (P @ K.T)[:, :2] / P[:, 2:]
    X1 = X @ R.T + t
    return (proj(X) + rng.normal(0, noise, (len(X), 2))).astype(np.float64), (proj(X1) + rng.normal(0, noise, (len(X), 2))).astype(np.float64)


def test_mono_takes_forward_motion_over_the_planar_twin_and_keeps_a_real_sideways_motion():
    """Tracks on one facade beside a camera driving forward fit two motions: the true one and its twin
    from the homography's other decomposition, which translates along the facade's normal. The twin is
    what RANSAC picked on rendered replays of KITTI's motions, turning the path by degrees in a frame;
    the check takes forward motion instead. Where the scene has depth and the camera truly moves
    sideways, forward motion explains few tracks and the essential matrix's motion stays."""
    from clvo.baselines.mono import MonoConfig

    K = np.array([[360.0, 0, 320], [0, 360.0, 96], [0, 0, 1]])
    R = Rotation.from_euler("y", 0.5, degrees=True).as_matrix()
    t = np.array([0.0, 0.0, -0.8])
    rng = np.random.default_rng(0)
    facade = np.stack([np.full(400, -4.0), rng.uniform(-2.5, 1.5, 400), rng.uniform(6, 30, 400)], 1)  # x = -4 m, normal along x
    p0, p1 = _two_views(facade, R, t, K, 0.2, 1)
    H, _ = cv2.findHomography(p0, p1)
    _, Rs, ts, _ = cv2.decomposeHomographyMat(H, K)
    twin = max(range(len(Rs)), key=lambda i: abs(ts[i].ravel()[0]) / np.linalg.norm(ts[i]))
    R_twin, t_twin = Rs[twin], ts[twin] / np.linalg.norm(ts[twin])
    assert abs(t_twin.ravel()[0]) > 0.5  # the twin does translate sideways, with a rotation of its own
    vo = MonoVO(K, MonoConfig())
    mask = np.ones((len(p0), 1), np.uint8)
    _, R_out, t_out, _, from_prior = vo._check_against_forward(p0, p1, R_twin, t_twin, mask, len(p0))
    assert from_prior
    assert np.degrees(Rotation.from_matrix(R_out.T @ R).magnitude()) < 0.2
    assert np.degrees(np.arccos(t_out.ravel() @ t / np.linalg.norm(t))) < 5.0

    scene = np.stack([rng.uniform(-8, 8, 400), rng.uniform(-3, 1.6, 400), rng.uniform(4, 40, 400)], 1)
    side = np.array([-0.5, 0.0, -0.1])
    p0, p1 = _two_views(scene, np.eye(3), side, K, 0.2, 2)
    E, m = cv2.findEssentialMat(p0, p1, K, cv2.RANSAC, 0.999, 1.0)
    n, R_e, t_e, m = cv2.recoverPose(E, p0, p1, K, mask=m)
    _, R_out, t_out, _, from_prior = vo._check_against_forward(p0, p1, R_e, t_e, m, n)
    assert not from_prior
    assert np.degrees(np.arccos(t_out.ravel() @ side / np.linalg.norm(side))) < 3.0


def test_mono_takes_a_backward_translation_forwards():
    """In open country the tracks are a few far points and the road: recoverPose's cheirality then put the
    translation behind the camera on runs of frames of rendered replays (KITTI 09's frames 149-158: 176-178
    degrees off), and the forward check's refinement, whose own cheirality test sent it back too, did not save
    them. The essential matrix is the same for t and -t; a driving camera's is the forward one, taken as it is
    (rotation and direction exactly the essential matrix's, no refinement). Off, the refinement decides."""
    from clvo.baselines.mono import MonoConfig

    K = np.array([[360.0, 0, 320], [0, 360.0, 96], [0, 0, 1]])
    R = Rotation.from_euler("y", 0.3, degrees=True).as_matrix()
    t = np.array([0.02, 0.0, -1.0])
    rng = np.random.default_rng(1)
    scene = np.stack([rng.uniform(-8, 8, 300), rng.uniform(-3, 1.6, 300), rng.uniform(30, 150, 300)], 1)
    p0, p1 = _two_views(scene, R, t, K, 0.2, 3)
    mask = np.ones((len(p0), 1), np.uint8)
    back = -t[:, None] / np.linalg.norm(t)
    _, R_out, t_out, _, from_prior = MonoVO(K, MonoConfig())._check_against_forward(p0, p1, R, back, mask, len(p0))
    assert not from_prior
    np.testing.assert_allclose(t_out, -back)
    np.testing.assert_allclose(R_out, R)
    _, _, t_off, _, from_prior = MonoVO(K, MonoConfig(flip_backward=False))._check_against_forward(p0, p1, R, back, mask, len(p0))
    assert from_prior and not np.allclose(t_off, -back, atol=1e-3)


def test_rotation_from_tracks_without_parallax_where_the_essential_matrix_finds_none():
    """A camera turning 3 degrees on the spot: every track fits an essential matrix and recoverPose keeps almost
    none of them (the points triangulate beyond its range), the failure that left a handheld camera's fast turns
    with the previous frame's rotation. One rotation turns the tracks' bearings onto each other: found to a
    hundredth of a degree among 30 % wrong tracks, which it tells apart."""
    from clvo.baselines.rotation import kabsch, rotation_only

    K = np.array([[525.0, 0, 320], [0, 525.0, 240], [0, 0, 1]])
    rng = np.random.default_rng(0)
    X = np.stack([rng.uniform(-3, 3, 400), rng.uniform(-2, 2, 400), rng.uniform(2, 8, 400)], 1)
    R = Rotation.from_rotvec(np.radians(3.0) * np.array([0.3, 0.9, 0.1]) / np.linalg.norm([0.3, 0.9, 0.1])).as_matrix()
    p0, p1 = _two_views(X, R, np.zeros(3), K, 0.3, 1)
    E, m = cv2.findEssentialMat(p0, p1, K, cv2.RANSAC, 0.999, 1.0)
    assert cv2.recoverPose(E, p0, p1, K, mask=m)[0] < 30
    wrong = rng.random(len(p1)) < 0.3
    p1[wrong] += rng.uniform(-40, 40, (wrong.sum(), 2))
    R_est, inl = rotation_only(p0, p1, K, 2.0, np.random.default_rng(0))
    assert np.degrees(Rotation.from_matrix(R_est.T @ R).magnitude()) < 0.01
    assert (inl == ~wrong).mean() > 0.97
    b0 = rng.normal(size=(5, 4, 3))
    Rs = Rotation.random(5, random_state=1).as_matrix()
    np.testing.assert_allclose(kabsch(b0, b0 @ np.swapaxes(Rs, 1, 2)), Rs, atol=1e-9)


def test_mono_keeps_the_rotation_of_a_camera_turning_on_the_spot():
    """A handheld pan (yaw sweeping 25 degrees at 0.5 Hz, pitch 5 degrees, up to 2.6 degrees a frame at 30 Hz) with
    no translation at all, as a user turning on the spot in TUM RGB-D's handheld sequences: the rotation comes from
    the tracks in every frame, also in the frames that wait for parallax and the ones after the last key frame. The
    five-point pipeline alone had too few inliers on 30 of these 40 frames and a rotation error of 1.6 degrees a
    frame, as large as the motion; the measured error now is 0.03."""
    from clvo.baselines.sequence import mono_config
    from clvo.geometry.np_se3 import euler_matrix, homogeneous, rot_y

    n = 40
    seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=n, height=192, width=256, seed=0, motion="walk"), 0, n, Path("unused"))
    t = np.arange(n) / 30
    R = rot_y(np.radians(25) * np.sin(np.pi * t)) @ euler_matrix("xz", np.stack([np.radians(5) * np.sin(0.6 * np.pi * t), 0 * t], 1))
    poses = seq.path.poses[0] @ homogeneous(R, np.zeros((n, 3)))
    left = [cv2.cvtColor(seq.photo.apply(seq.renderer.render(T)[0], k), cv2.COLOR_RGB2GRAY) for k, T in enumerate(poses)]
    est, log = MonoVO(seq.camera.K, mono_config(None)).run(left)
    rot, _, _, _ = per_frame(poses, est)
    motion = np.degrees(Rotation.from_matrix((np.linalg.inv(poses[:-1]) @ poses[1:])[:, :3, :3]).magnitude())
    assert np.sqrt(np.mean(rot**2)) < 0.1 * np.sqrt(np.mean(motion**2)), (np.sqrt(np.mean(rot**2)), [r["state"] for r in log])
    assert rot.max() < 0.3


def test_mono_without_a_road_is_up_to_scale_and_carries_it_on():
    """A helmet camera walking from rest (clvo's walk: 0 to 1.4 m/s in 2 s, a yaw sweep of 20-30 degrees) with
    ``camera_height=None``: no ground, no car's priors, each motion's length from the depths of the tracks it
    shares with the last. After one scale for the whole run, the path's shape holds (ATE after Sim(3) under 5 % of
    it; seeds 0-3 of the walk gave 0.7-3.8 %), and so does the start from rest: the speed over frames 10-40 against
    frames 45-75, 0.48 in the truth, was 0.48-0.73 over seeds 0-3 where a constant step would give about 1. The
    rotation error a frame was 0.16-0.32 of the motion's."""
    from clvo.baselines.sequence import mono_config

    n = 90
    seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=n, height=192, width=256, seed=2, motion="walk"), 0, n, Path("unused"))
    left = [cv2.cvtColor(seq.photo.apply(seq.renderer.render(T)[0], k), cv2.COLOR_RGB2GRAY) for k, T in enumerate(seq.path.poses)]
    est, log = MonoVO(seq.camera.K, mono_config(None)).run(left)
    gt = seq.path.poses
    rot, step_gt, step_est, _ = per_frame(gt, est)
    assert not any(r["state"].startswith("no_ground") for r in log)
    assert ate(gt, est, "sim3")[0] < 0.05 * step_gt.sum()
    speed = lambda s: s[10:40].sum() / s[45:75].sum()
    assert 0.7 < speed(step_est) / speed(step_gt) < 1.6, (speed(step_est), speed(step_gt))
    motion = np.degrees(Rotation.from_matrix((np.linalg.inv(gt[:-1]) @ gt[1:])[:, :3, :3]).magnitude())
    assert np.sqrt(np.mean(rot**2)) < 0.35 * np.sqrt(np.mean(motion**2))


def test_baseline_cli_without_a_camera_height_says_up_to_scale(tmp_path, capsys):
    """``clvo baseline mono --camera-height none``: a pose a frame, and the summary says the poses are up to scale."""
    from clvo.synth.generate import generate_dataset

    generate_dataset(tmp_path / "root", SynthConfig(sequences=["00"], frames=12, height=64, width=192, seed=4), progress=False)
    args = ["baseline", "mono", "--data", str(tmp_path / "root"), "--sequences", "00", "--out", str(tmp_path / "m"), "--no-progress"]
    assert main(args + ["--camera-height", "none"]) == 0
    assert "up to scale" in capsys.readouterr().out
    assert len(read_kitti_poses(tmp_path / "m" / "00.txt").poses) == 12


def test_an_unknown_ground_or_scale_is_refused_before_any_frame():
    """A misspelt setting fails at construction, not after a run has tracked up to its first scaled frame."""
    from clvo.baselines.mono import MonoConfig

    K = np.array([[360.0, 0, 320], [0, 360.0, 96], [0, 0, 1]])
    with pytest.raises(ValueError, match="ground must be road, points or none, got 'plane'"):
        MonoVO(K, MonoConfig(ground="plane"))
    with pytest.raises(ValueError, match="scale_mode must be height or gt"):
        MonoVO(K, MonoConfig(scale_mode="metric"))


def test_mono_takes_the_refined_forward_motion_when_cheirality_points_it_backwards():
    """On open road (tarmac, grass and far points: the ends of KITTI 02 and 09's replays) the essential
    matrix moved the camera 55-85 degrees sideways and turned it by 1.4-6.5 degrees in one frame;
    forward motion refined on the same tracks explained as many of them (0.99-1.1 times), but
    ``recoverPose`` on it put the scene behind the camera and chose the backward motion, so the
    sideways one stayed. As for the essential matrix's own motion, a backward translation is the same
    essential matrix as the forward one: the refined forward motion is taken. Here every track is one
    that only a backward motion puts in front of both cameras; without ``flip_backward`` the sideways
    motion stays, as before."""
    from clvo.baselines.mono import MonoConfig, refine_motion

    K = np.array([[360.0, 0, 320], [0, 360.0, 96], [0, 0, 1]])
    R = Rotation.from_euler("y", 0.3, degrees=True).as_matrix()
    rng = np.random.default_rng(0)
    scene = np.stack([rng.uniform(-8, 8, 300), rng.uniform(-3, 1.6, 300), rng.uniform(20, 60, 300)], 1)
    p0, p1 = _two_views(scene, R, np.array([0.0, 0.0, 1.0]), K, 0.2, 10)
    side = np.array([[-np.sin(np.radians(60))], [0.0], [-np.cos(np.radians(60))]])
    mask = np.ones((len(p0), 1), np.uint8)
    ahead = np.array([0.0, 0.0, -1.0])
    assert refine_motion(p0, p1, K, np.eye(3), ahead, 1.0)[1] @ ahead > 0.99  # the sign it starts from (a machine once ended at -t)
    n, R_out, t_out, _, from_prior = MonoVO(K, MonoConfig())._check_against_forward(p0, p1, R, side, mask, 300)
    assert from_prior and n == 300
    assert np.degrees(np.arccos(-t_out.ravel()[2])) < 3.0  # straight ahead (the scene comes towards the camera: -z)
    assert np.degrees(Rotation.from_matrix(R_out.T @ R).magnitude()) < 0.2
    n, _, t_out, _, from_prior = MonoVO(K, MonoConfig(flip_backward=False))._check_against_forward(p0, p1, R, side, mask, 300)
    assert not from_prior and np.allclose(t_out, side)

