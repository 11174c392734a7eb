"""The synthetic world: geometry of the renders against their own ground truth, the files it
writes, determinism, motion models and bad input."""

import hashlib
import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.cli.main import main
from clvo.io import read_kitti_calib, read_kitti_poses, read_kitti_times, write_kitti_poses
from clvo.synth import SynthConfig, car_path, generate_dataset, kitti_camera, replay_path, walk_path
from clvo.synth.generate import SequenceRenderer, check_size, make_path

from .conftest import shared


def warp_residual(img_t, img_next, depth, K, T_t, T_next):
    """Mean |I_t - I_{t+1}(warp)| over pixels with depth that land inside frame t+1."""
    H, W = depth.shape
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    ok = np.isfinite(depth) & (depth > 0)
    z = np.where(ok, depth, 1.0)
    X = np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z, np.ones_like(z)], -1)
    Xn = X @ (np.linalg.inv(T_next) @ T_t).T
    un = K[0, 0] * Xn[..., 0] / Xn[..., 2] + K[0, 2]
    vn = K[1, 1] * Xn[..., 1] / Xn[..., 2] + K[1, 2]
    inside = ok & (Xn[..., 2] > 0.1) & (un > 1) & (un < W - 2) & (vn > 1) & (vn < H - 2)
    warped = cv2.remap(img_next.astype(np.float32), un.astype(np.float32), vn.astype(np.float32), cv2.INTER_LINEAR)
    return float(np.abs(warped - img_t.astype(np.float32))[inside].mean()), inside.mean()


@pytest.fixture(scope="module")
def car_frames():
    """Linear renders (no photometric effects) of consecutive frames of a car path at 192x640."""
    cfg = SynthConfig(sequences=["00"], frames=300, height=192, width=640, photometric=False)
    seq = SequenceRenderer(cfg, 0, 300, Path("unused"))
    speed = np.linalg.norm(np.diff(seq.path.poses[:, :3, 3], axis=0), axis=1) * 10
    k = int(np.flatnonzero(speed > 5)[0])
    out = {}
    for j in (k, k + 1, k + 2):
        rgb, hits = seq.renderer.render(seq.path.poses[j])
        out[j] = (rgb, hits)
    return seq, k, out


def test_photometric_warp_with_true_pose_is_small_and_with_wrong_pose_large(car_frames):
    seq, k, frames = car_frames
    K, P = seq.camera.K, seq.path.poses
    (img_t, hits_t), (img_n, _) = frames[k], frames[k + 1]
    true, coverage = warp_residual(img_t, img_n, hits_t.depth, K, P[k], P[k + 1])
    assert coverage > 0.5
    wrong_R = P[k + 1].copy()
    wrong_R[:3, :3] = wrong_R[:3, :3] @ Rotation.from_euler("y", 1.0, degrees=True).as_matrix()
    wrong_t = P[k + 1].copy()
    wrong_t[:3, 3] += wrong_t[:3, :3] @ np.array([0.3, 0.0, 0.0])
    r_rot, _ = warp_residual(img_t, img_n, hits_t.depth, K, P[k], wrong_R)
    r_trans, _ = warp_residual(img_t, img_n, hits_t.depth, K, P[k], wrong_t)
    assert true < 0.02  # of a [0, 1] intensity range
    assert r_rot > 3 * true and r_trans > 2 * true


def test_stereo_pair_agrees_with_depth_and_baseline(car_frames):
    seq, k, frames = car_frames
    right = seq.path.poses[k] @ np.diag([1.0, 1.0, 1.0, 1.0])
    right[:3, 3] += seq.path.poses[k][:3, :3] @ np.array([seq.camera.baseline, 0, 0])
    img_r, _ = seq.renderer.render(right)
    img_l, hits = frames[k]
    res, coverage = warp_residual(img_l, img_r, hits.depth, seq.camera.K, seq.path.poses[k], right)
    assert coverage > 0.5 and res < 0.02


def test_five_point_essential_matrix_recovers_the_rotation(car_frames):
    seq, _, _ = car_frames
    P = seq.path.poses
    rel_all = np.linalg.inv(P[1:]) @ P[:-1]
    angle = np.degrees(Rotation.from_matrix(rel_all[:, :3, :3]).magnitude())
    speed = np.linalg.norm(rel_all[:, :3, 3], axis=1)
    # Consecutive frames in a gentle curve at speed: the rotation of a KITTI frame, with enough
    # baseline for the five-point problem to be well conditioned.
    k = int(np.flatnonzero((angle > 0.1) & (speed > 0.8))[0])
    to_grey = lambda rgb: cv2.cvtColor((np.clip(rgb, 0, 1) ** (1 / 2.2) * 255).astype(np.uint8), cv2.COLOR_RGB2GRAY)
    g1, g2 = to_grey(seq.renderer.render(P[k])[0]), to_grey(seq.renderer.render(P[k + 1])[0])
    p1 = cv2.goodFeaturesToTrack(g1, 3000, 0.005, 4)
    p2, st, _ = cv2.calcOpticalFlowPyrLK(g1, g2, p1, None, winSize=(21, 21), maxLevel=3)
    back, st2, _ = cv2.calcOpticalFlowPyrLK(g2, g1, p2, None, winSize=(21, 21), maxLevel=3)
    ok = (st.ravel() == 1) & (st2.ravel() == 1) & (np.linalg.norm(back - p1, axis=-1).ravel() < 0.1)
    p1, p2 = p1[ok].reshape(-1, 2), p2[ok].reshape(-1, 2)
    assert len(p1) > 200
    K = seq.camera.K
    E, inl = cv2.findEssentialMat(p1, p2, K, cv2.USAC_ACCURATE, 0.999, 0.3)
    _, R, t, _ = cv2.recoverPose(E, p1, p2, K, mask=inl)
    rel = rel_all[k]  # x_{k+1} = R x_k + t
    err = np.degrees(Rotation.from_matrix(R.T @ rel[:3, :3]).magnitude())
    assert err < 0.05, f"rotation error {err:.3f} deg of a {angle[k]:.3f} deg rotation"
    t_gt = rel[:3, 3] / np.linalg.norm(rel[:3, 3])
    assert np.degrees(np.arccos(np.clip(float(t.ravel() @ t_gt), -1, 1))) < 3.0


@pytest.fixture(scope="module")
def small_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("synth")
    cfg = SynthConfig(sequences=["00", "01"], frames=[8, 5], height=128, width=384, stereo=True, depth=True, flow=True, seed=7)
    manifest = generate_dataset(root / "a", cfg, progress=False)
    return root, cfg, manifest


def _digest(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_layout_and_files_read_back(small_dataset):
    root, cfg, manifest = small_dataset
    a = root / "a"
    for name, n in (("00", 8), ("01", 5)):
        d = a / "sequences" / name
        assert len(list((d / "image_2").glob("*.png"))) == n and len(list((d / "image_3").glob("*.png"))) == n
        assert len(list((d / "depth").glob("*.png"))) == n and len(list((d / "flow").glob("*.png"))) == n - 1
        img = cv2.imread(str(d / "image_2" / "000000.png"))
        assert img.shape == (128, 384, 3) and img.std() > 10
        poses = read_kitti_poses(a / "poses" / f"{name}.txt").poses
        expected = make_path(cfg, ["00", "01"].index(name), n).poses
        assert np.array_equal(poses, expected)  # bit-exact through clvo.io
        np.testing.assert_allclose(read_kitti_times(d / "times.txt"), np.arange(n) / 10.0, atol=1e-6)
        calib = read_kitti_calib(d / "calib.txt")
        np.testing.assert_allclose(calib["P2"][:, :3], kitti_camera(128, 384).K, rtol=1e-10)
        assert calib["P3"][0, 3] == pytest.approx(-0.54 * calib["P3"][0, 0])
    assert manifest["seed"] == 7 and manifest["sequences"]["01"]["frames"] == 5
    assert json.loads((a / "manifest.json").read_text())["config"]["stereo"] is True


def written_and_expected_flow(root: Path, name: str, k: int):
    """(the flow PNG of frame ``k``, the flow its depth PNG, poses and calib.txt imply, the pixels
    valid in both), all read back from the written files."""
    d = root / "sequences" / name
    depth = cv2.imread(str(d / "depth" / f"{k:06d}.png"), cv2.IMREAD_UNCHANGED).astype(np.float64) / 1000.0
    enc = cv2.imread(str(d / "flow" / f"{k:06d}.png"), cv2.IMREAD_UNCHANGED).astype(np.float64)
    flow = np.stack([(enc[..., 2] - 2**15) / 64.0, (enc[..., 1] - 2**15) / 64.0], -1)
    poses = read_kitti_poses(root / "poses" / f"{name}.txt").poses
    K = read_kitti_calib(d / "calib.txt")["P2"][:, :3]
    H, W = depth.shape
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    X = np.stack([(u - K[0, 2]) / K[0, 0] * depth, (v - K[1, 2]) / K[1, 1] * depth, depth, np.ones_like(depth)], -1)
    Xn = X @ (np.linalg.inv(poses[k + 1]) @ poses[k]).T
    expected = np.stack([K[0, 0] * Xn[..., 0] / Xn[..., 2] + K[0, 2] - u, K[1, 1] * Xn[..., 1] / Xn[..., 2] + K[1, 2] - v], -1)
    return flow, expected, (enc[..., 0] > 0) & (depth > 0)


def test_flow_ground_truth_agrees_with_depth_and_pose(small_dataset):
    root, cfg, _ = small_dataset
    flow, expected, both = written_and_expected_flow(root / "a", "00", 5)
    assert both.mean() > 0.5
    err = np.linalg.norm(flow - expected, axis=-1)[both]
    assert np.percentile(err, 99) < 0.05 and err.max() < 0.5
    assert np.abs(flow[both]).max() > 1.0  # the camera moves: the flow is not trivially zero


def test_same_seed_same_bytes_other_seed_other_bytes(small_dataset):
    root, cfg, _ = small_dataset
    generate_dataset(root / "b", cfg, progress=False, workers=2)  # 2 workers: same bytes as 1
    assert _digest(root / "a") == _digest(root / "b")
    import dataclasses

    generate_dataset(root / "c", dataclasses.replace(cfg, seed=8, sequences=["00"], frames=2), progress=False)
    a0 = (root / "a" / "sequences" / "00" / "image_2" / "000001.png").read_bytes()
    assert (root / "c" / "sequences" / "00" / "image_2" / "000001.png").read_bytes() != a0



def test_a_sequences_world_comes_from_its_place_in_the_list_not_its_name(tmp_path):
    """As ``clvo synth --help`` says: ``--sequences 06`` alone renders the first world, under 06's name."""
    cfg = SynthConfig(sequences=["00", "01"], frames=3, height=64, width=192, seed=4, photometric=False)
    generate_dataset(tmp_path / "both", cfg, progress=False)
    generate_dataset(tmp_path / "06", SynthConfig(sequences=["06"], frames=3, height=64, width=192, seed=4, photometric=False), progress=False)
    img = lambda root, n: (root / "sequences" / n / "image_2" / "000002.png").read_bytes()
    assert img(tmp_path / "06", "06") == img(tmp_path / "both", "00") != img(tmp_path / "both", "01")

def test_clvo_metrics_reads_synthetic_ground_truth(small_dataset, tmp_path):
    root, _, _ = small_dataset
    gt = root / "a" / "poses"
    est = tmp_path / "est"
    for p in gt.glob("*.txt"):
        poses = read_kitti_poses(p).poses
        poses[:, :3, 3] *= 1.1
        write_kitti_poses(est / p.name, poses)
    assert main(["metrics", "--gt", str(gt), "--est", str(est), "--out", str(tmp_path / "m"), "--no-plots"]) == 0
    m = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert set(m["sequences"]) == {"00", "01"}
    assert m["sequences"]["00"]["ate_rmse_sim3_m"] < 1e-6 < m["sequences"]["00"]["ate_rmse_m"]


def test_car_motion_model():
    p = car_path(1500, seed=3)
    assert np.array_equal(p.poses[0], np.eye(4))
    speed = np.linalg.norm(np.diff(p.poses[:, :3, 3], axis=0), axis=1) * 10
    assert speed.max() <= 15.0 + 0.2 and speed.max() > 9
    assert (speed[50:] < 0.05).sum() >= 10  # it stops at some junction for at least a second
    accel = np.diff(speed) * 10
    assert np.percentile(np.abs(accel), 99) < 3.5  # smooth acceleration, m/s^2
    heading = np.unwrap(np.arctan2(p.poses[:, 0, 2], p.poses[:, 2, 2]))
    assert np.abs(heading[-1] - heading[0]) > np.radians(80) or np.ptp(heading) > np.radians(80)  # it turns
    height = p.centre[0, 1] - p.poses[:, 1, 3]
    assert np.allclose(height, 1.65, atol=0.02)
    rel = np.linalg.inv(p.poses[:-1]) @ p.poses[1:]
    euler = Rotation.from_matrix(rel[:, :3, :3]).as_euler("YXZ", degrees=True)
    assert 0.01 < np.std(euler[:, 1]) < 0.5 and 0.01 < np.std(euler[:, 2]) < 0.5  # pitch and roll jolts


def test_car_bends_yaw_fast_at_speed_where_town_turns_are_slow():
    """``--motion car-bends`` exists for a camera yawing quickly at speed (a motorway ramp): the town
    car takes every turn sharper than 1.5 degrees a frame below 0.65 m a frame (4-6 m/s), the bends
    take most of theirs faster, without stopping and without a lateral acceleration over 5 m/s^2."""

    def steps(bends: bool):
        speed, yaw = [], []
        for seed in range(6):
            p = car_path(400, seed=seed, max_speed=20.0, bends=bends)
            rel = np.linalg.inv(p.poses[:-1]) @ p.poses[1:]
            speed.append(np.linalg.norm(rel[:, :3, 3], axis=1))
            yaw.append(np.abs(Rotation.from_matrix(rel[:, :3, :3]).as_rotvec()[:, 1]))
        return np.concatenate(speed), np.concatenate(yaw)

    town_speed, town_yaw = steps(False)
    sharp = town_yaw > np.radians(1.5)
    assert sharp.sum() > 50 and np.percentile(town_speed[sharp], 90) < 0.65
    speed, yaw = steps(True)
    sharp = yaw > np.radians(1.5)
    assert sharp.sum() > 50 and np.median(speed[sharp]) > 0.9
    under_way = np.linalg.norm(np.diff(car_path(400, seed=7, bends=True).poses[:, :3, 3], axis=0), axis=1)[40:]
    assert under_way.min() > 0.2  # no junction stops once under way
    lateral = (speed * 10) * (yaw * 10)  # v * yaw rate, m/s^2
    assert np.percentile(lateral, 99.5) < 5.5
    assert np.array_equal(car_path(50, seed=1).poses, car_path(50, seed=1, bends=False).poses)


def test_walk_motion_model():
    p = walk_path(900, seed=4)
    assert np.allclose(np.diff(p.stamps), 1 / 30)
    pos = p.poses[:, :3, 3]
    speed = np.linalg.norm(np.diff(pos[:, [0, 2]], axis=0), axis=1) * 30
    assert 1.1 < np.median(speed) < 1.6
    walk_dir = np.arctan2(np.gradient(pos[:, 0]), np.gradient(pos[:, 2]))
    look = np.arctan2(p.poses[:, 0, 2], p.poses[:, 2, 2])
    sweep = np.degrees(np.angle(np.exp(1j * (look - walk_dir))))
    assert np.percentile(np.abs(sweep[60:]), 95) > 12  # the sweeping yaw zig-zag
    assert 0.01 < np.std(pos[:, 1]) < 0.05  # head bob of a few centimetres
    assert 0 < p.occluder.mean() < 0.5


def test_replay_follows_the_file_exactly(tmp_path):
    src = shared("kitti_poses", "04.txt")
    cfg = SynthConfig(sequences=["00"], frames=20, height=64, width=192, motion=f"replay:{src}")
    generate_dataset(tmp_path / "r", cfg, progress=False)
    written = read_kitti_poses(tmp_path / "r" / "poses" / "00.txt").poses
    assert np.array_equal(written, read_kitti_poses(src).poses[:20])
    path = replay_path(read_kitti_poses(src).poses)
    i = np.argmin(np.linalg.norm(path.centre[:, [0, 2]] - path.poses[100, [0, 2], 3], axis=1))
    assert path.centre[i, 1] - path.poses[100, 1, 3] == pytest.approx(1.65, abs=0.1)


def test_a_sloping_road_is_one_smooth_surface():
    """A replayed path that climbs at a constant 8 % grade (KITTI 02 climbs 7-9 % a grade for
    60 frames): the rendered ground under the camera is the plane of that slope to the millimetre.
    The nearest centreline sample's height made it terraces of 1 m, 8 cm a step, and the road plane
    seen through its homography then gave no scale at all."""
    from clvo.synth.render import Renderer
    from clvo.synth.world import GROUND, build_world

    grade, n = 0.08, 120
    pitch = np.arctan(grade)
    z = np.arange(n) * 1.0
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, 1, 3], poses[:, 2, 3] = -grade * z, z  # y down: climbing
    poses[:, :3, :3] = Rotation.from_euler("x", pitch).as_matrix()  # the camera pitched up along the road
    path = replay_path(poses)
    world = build_world(path, seed=3)
    hits = Renderer(world, kitti_camera(192, 640)).cast(poses[60])
    X = hits.points[(hits.material == GROUND) & (hits.depth < 30.0)]
    road = np.abs(X[:, 0]) < world.half_width
    assert road.sum() > 10_000
    plane_y = 1.65 - grade * X[road, 2]  # the road laid 1.65 m below the camera path
    assert np.abs(X[road, 1] - plane_y).max() < 0.005


def test_a_replay_steeper_than_a_road_is_named(tmp_path, capsys):
    """KITTI 08's ground truth rises 0.18 m every frame over its first 100 frames, also while the car
    stands (frames 20-45 move 2-7 cm a frame): its replay's road climbs about a metre a metre, and
    ``clvo synth`` says so; KITTI 04's climbs at most 5 % (both measured from the shared pose files)."""
    from clvo.synth.motion import MAX_ROAD_GRADE, steepest_grade

    def grade(n):
        return steepest_grade(replay_path(read_kitti_poses(shared("kitti_poses", f"{n}.txt")).poses[:160]))

    g08, first, last = grade("08")
    assert g08 > 2 * MAX_ROAD_GRADE and 10 <= first < last <= 70
    assert grade("04")[0] < 0.06
    assert main(["synth", "--out", str(tmp_path / "s"), "--motion", f"replay:{shared('kitti_poses', '08.txt')}", "--frames", "40",
                 "--size", "64x192", "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "warning: sequence 00" in err and "no road is that steep" in err
    manifest = json.loads((tmp_path / "s" / "manifest.json").read_text())
    assert manifest["sequences"]["00"]["steepest_grade"]["grade"] > MAX_ROAD_GRADE


def test_bad_input_messages(tmp_path, capsys):
    with pytest.raises(ValueError, match=r"height 190 not a multiple of 64.*--size 192x640"):
        check_size(190, 640)
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.txt").write_text("precious")
    cfg = SynthConfig(sequences=["00"], frames=2, height=64, width=128)
    with pytest.raises(FileExistsError, match="--overwrite"):
        generate_dataset(tmp_path / "full", cfg, progress=False)
    assert (tmp_path / "full" / "keep.txt").exists()
    assert main(["synth", "--out", str(tmp_path / "x"), "--size", "100x200"]) == 2
    assert "not a multiple of 64" in capsys.readouterr().err
    assert main(["synth", "--out", str(tmp_path / "y"), "--motion", f"replay:{tmp_path / 'missing.txt'}", "--size", "64x128"]) == 2
    assert "missing.txt: no such file" in capsys.readouterr().err
    (tmp_path / "bad.txt").write_text("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 zz 0 0 1 0\n")
    assert main(["synth", "--out", str(tmp_path / "z"), "--motion", f"replay:{tmp_path / 'bad.txt'}", "--size", "64x128"]) == 2
    assert "bad.txt:2:" in capsys.readouterr().err
    (tmp_path / "tum.txt").write_text("0 0 0 0 0 0 0 1\n0.1 0 0 1 0 0 0 1\n")
    assert main(["synth", "--out", str(tmp_path / "t"), "--motion", f"replay:{tmp_path / 'tum.txt'}", "--size", "64x128"]) == 2
    err = capsys.readouterr().err
    assert "tum.txt:1:" in err and "KITTI pose file" in err and "--format" not in err  # synth has no --format to pass
    assert main(["synth", "--out", str(tmp_path / "w"), "--size", "64by128"]) == 2
    assert "--size must be HEIGHTxWIDTH" in capsys.readouterr().err


def test_cli_synth_small_run(tmp_path):
    out = tmp_path / "s"
    assert main(["synth", "--out", str(out), "--sequences", "03-04", "--frames", "3", "--size", "64x128", "--seed", "1"]) == 0
    assert sorted(p.name for p in (out / "poses").iterdir()) == ["03.txt", "04.txt"]
    assert main(["synth", "--out", str(out), "--sequences", "05", "--frames", "2", "--size", "64x128"]) == 2
    assert main(["synth", "--out", str(out), "--sequences", "05", "--frames", "2", "--size", "64x128", "--overwrite"]) == 0
    assert sorted(p.name for p in (out / "poses").iterdir()) == ["05.txt"]


def test_cli_preset_names_are_the_renderers_presets():
    from clvo.cli.synth import PRESET_NAMES
    from clvo.synth.generate import PRESETS

    assert PRESET_NAMES == list(PRESETS)
