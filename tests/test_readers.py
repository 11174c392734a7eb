"""Readers of TUM RGB-D, EuRoC, Malaga, mocap, image folders and videos; interpolation; conversion
to the KITTI layout and back. Expected values are computed by hand here (explicit formulas), not by
the code under test."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.cli.main import main
from clvo.io import FormatError, read_euroc_csv, read_kitti_poses, read_tum
from clvo.recordings.convert import write_kitti_sequence
from clvo.recordings.interpolate import interpolate_poses
from clvo.recordings.readers import MocapColumns, read_euroc, read_image_folder, read_kitti, read_malaga, read_mocap, read_tum_rgbd, read_video
from clvo.recordings.recording import Camera

from .conftest import shared


def textured(h: int, w: int, seed: int, colour: bool = True) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.integers(0, 256, (h, w, 3), dtype=np.uint8), (5, 5), 0)
    return img if colour else img[:, :, 0].copy()


def slerp_by_hand(q0: np.ndarray, q1: np.ndarray, u: float) -> np.ndarray:
    """Shoemake's formula on unit quaternions (x, y, z, w), shortest arc."""
    if np.dot(q0, q1) < 0:
        q1 = -q1
    theta = np.arccos(np.clip(np.dot(q0, q1), -1, 1))
    if theta < 1e-12:
        return q0
    return (np.sin((1 - u) * theta) * q0 + np.sin(u * theta) * q1) / np.sin(theta)


def quat_to_matrix_by_hand(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


# --- interpolation -------------------------------------------------------------------------------

def test_interpolation_is_linear_in_translation_and_slerp_in_rotation():
    a, b = np.eye(4), np.eye(4)
    b[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # 90 degrees about z
    b[:3, 3] = [2, 0, 4]
    poses, keep = interpolate_poses(np.array([10.0, 11.0]), np.stack([a, b]), np.array([9.9, 10.0, 10.25, 11.0, 11.1]))
    assert keep.tolist() == [False, True, True, True, False]
    c, s = np.cos(np.pi / 8), np.sin(np.pi / 8)  # a quarter of 90 degrees
    np.testing.assert_allclose(poses[2, :3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-12)
    np.testing.assert_allclose(poses[2, :3, 3], [0.5, 0, 1.0], atol=1e-12)
    np.testing.assert_allclose(poses[1], a, atol=1e-12)
    np.testing.assert_allclose(poses[3], b, atol=1e-12)
    assert np.isnan(poses[0]).all()


def test_interpolation_does_not_bridge_gaps():
    T = np.tile(np.eye(4), (4, 1, 1))
    _, keep = interpolate_poses(np.array([0.0, 0.01, 0.5, 0.51]), T, np.array([0.005, 0.2, 0.505]), max_gap=0.05)
    assert keep.tolist() == [True, False, True]
    _, keep = interpolate_poses(np.array([0.0, 0.01, 0.02, 5.0]), T, np.array([0.02, 5.0]), max_gap=0.05)
    assert keep.tolist() == [True, True]  # samples on either side of a gap are served as they are


# --- TUM RGB-D on the real fr1/xyz ground truth ----------------------------------------------------

def tum_tree(tmp_path: Path, stamps: np.ndarray, name="rgbd_dataset_freiburg1_xyz", size=(48, 64)) -> Path:
    folder = tmp_path / name
    (folder / "rgb").mkdir(parents=True)
    lines = ["# color images", "# timestamp filename"]
    for i, t in enumerate(stamps):
        cv2.imwrite(str(folder / "rgb" / f"{t:.6f}.png"), textured(*size, seed=i))
        lines.append(f"{t:.6f} rgb/{t:.6f}.png")
    (folder / "rgb.txt").write_text("\n".join(lines) + "\n")
    (folder / "groundtruth.txt").write_text(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt").read_text())
    return folder


def test_tum_reader_interpolates_the_real_ground_truth_to_image_times(tmp_path):
    gt_rows = np.loadtxt(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt"))
    i = 40
    t0, t1 = gt_rows[i, 0], gt_rows[i + 1, 0]
    u = 0.3
    stamps = np.array([gt_rows[0, 0] - 1.0, t0 + u * (t1 - t0), gt_rows[i + 5, 0]])  # the first precedes the ground truth
    rec = read_tum_rgbd(tum_tree(tmp_path, stamps))
    assert len(rec) == 2 and rec.dropped == 1
    assert rec.notes and "dropped 1 of 3" in rec.notes[0]
    np.testing.assert_allclose(rec.stamps, stamps[1:])
    np.testing.assert_allclose(rec.poses[0, :3, 3], gt_rows[i, 1:4] + u * (gt_rows[i + 1, 1:4] - gt_rows[i, 1:4]), atol=1e-12)
    R = quat_to_matrix_by_hand(slerp_by_hand(gt_rows[i, 4:8] / np.linalg.norm(gt_rows[i, 4:8]), gt_rows[i + 1, 4:8] / np.linalg.norm(gt_rows[i + 1, 4:8]), u))
    np.testing.assert_allclose(rec.poses[0, :3, :3], R, atol=1e-9)
    np.testing.assert_allclose(rec.poses[1, :3, :3], quat_to_matrix_by_hand(gt_rows[i + 5, 4:8]), atol=1e-9)
    # fr1's published intrinsics and distortion
    np.testing.assert_allclose(rec.camera.K, [[517.3, 0, 318.6], [0, 516.5, 255.3], [0, 0, 1]])
    assert rec.camera.distortion is not None and rec.camera.distortion[0] == pytest.approx(0.2624)


def test_tum_to_kitti_and_back(tmp_path):
    gt = read_tum(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt"))
    stamps = gt.stamps[10:60:7] + 0.004
    src = tum_tree(tmp_path, stamps, name="rgbd_dataset_freiburg3_demo")  # fr3: no distortion, so pixels pass unchanged
    rec = read_tum_rgbd(src)
    out = tmp_path / "kitti"
    assert main(["convert", "--from", "tum", str(src), "--out", str(out), "--sequence", "03", "--no-progress"]) == 0
    back = read_kitti(out, "03", need_poses=True)
    assert len(back) == len(stamps)
    np.testing.assert_allclose(rec.stamps, stamps, atol=1e-6)  # rgb.txt holds microseconds
    np.testing.assert_allclose(back.stamps, rec.stamps - rec.stamps[0], atol=1e-8)
    np.testing.assert_allclose(back.poses, np.linalg.inv(rec.poses[0]) @ rec.poses, atol=1e-12)
    np.testing.assert_allclose(back.camera.K, [[535.4, 0, 320.1], [0, 539.2, 247.6], [0, 0, 1]], atol=1e-9)
    for (_, a), (_, b) in zip(rec.frames.frames(), back.frames.frames()):
        assert np.array_equal(a, b)
    info = json.loads((out / "sequences" / "03" / "convert.json").read_text())
    assert info["time_origin"] == pytest.approx(stamps[0]) and info["camera"] == "image_2"
    np.testing.assert_allclose(np.array(info["first_pose"]) @ back.poses[-1], rec.poses[-1], atol=1e-12)


def test_tum_reader_rejects_stamps_out_of_order(tmp_path):
    src = tum_tree(tmp_path, np.array([1305031102.2, 1305031102.3]))
    lines = (src / "rgb.txt").read_text().splitlines()
    lines[-1], lines[-2] = lines[-2], lines[-1]
    (src / "rgb.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(FormatError, match=r"rgb\.txt:4: time stamps must not decrease"):
        read_tum_rgbd(src)


# --- EuRoC on the real V1_02 ground truth ----------------------------------------------------------

# cam0's camera-to-body transform and intrinsics as published in EuRoC's cam0/sensor.yaml
T_BS = np.array([[0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975],
                 [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768],
                 [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949],
                 [0.0, 0.0, 0.0, 1.0]])
SENSOR_YAML = """# General sensor definitions.
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [{T}]

rate_hz: 20
resolution: [{w}, {h}]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
"""


def euroc_tree(tmp_path: Path, stamps_ns: list[int], size=(48, 64)) -> Path:
    root = tmp_path / "V1_02_medium" / "mav0"
    (root / "cam0" / "data").mkdir(parents=True)
    (root / "state_groundtruth_estimate0").mkdir()
    (root / "state_groundtruth_estimate0" / "data.csv").write_text(shared("tum_euroc", "V102_groundtruth.csv").read_text())
    (root / "cam0" / "sensor.yaml").write_text(SENSOR_YAML.format(T=", ".join(str(float(v)) for v in T_BS.ravel()), w=size[1], h=size[0]))
    rows = ["#timestamp [ns],filename"]
    for i, ns in enumerate(stamps_ns):
        cv2.imwrite(str(root / "cam0" / "data" / f"{ns}.png"), textured(*size, seed=i, colour=False))
        rows.append(f"{ns},{ns}.png")
    (root / "cam0" / "data.csv").write_text("\n".join(rows) + "\n")
    return root.parent


def test_euroc_reader_moves_body_poses_to_the_camera(tmp_path):
    lines = [ln for ln in shared("tum_euroc", "V102_groundtruth.csv").read_text().splitlines() if not ln.startswith("#")]
    ns = [int(lines[k].split(",")[0]) for k in (5, 30, 100)]
    rec = read_euroc(euroc_tree(tmp_path, ns))
    assert len(rec) == 3 and rec.dropped == 0
    for j, k in enumerate((5, 30, 100)):
        v = np.array(lines[k].split(",")[1:8], dtype=float)
        T_WB = np.eye(4)
        T_WB[:3, :3] = quat_to_matrix_by_hand(np.r_[v[4:7], v[3]])  # EuRoC stores w first
        T_WB[:3, 3] = v[:3]
        np.testing.assert_allclose(rec.poses[j], T_WB @ T_BS, atol=1e-6)
    np.testing.assert_allclose(rec.camera.K, [[458.654, 0, 367.215], [0, 457.296, 248.375], [0, 0, 1]])
    assert rec.camera.distortion[0] == pytest.approx(-0.28340811)


def test_euroc_conversion_undistorts_and_keeps_the_grey_camera(tmp_path):
    lines = [ln for ln in shared("tum_euroc", "V102_groundtruth.csv").read_text().splitlines() if not ln.startswith("#")]
    ns = [int(lines[k].split(",")[0]) for k in (5, 10, 15)]
    src = euroc_tree(tmp_path, ns, size=(96, 128))
    out = tmp_path / "kitti"
    assert main(["convert", "--from", "euroc", str(src), "--out", str(out), "--no-progress"]) == 0
    seq = out / "sequences" / "00"
    assert (seq / "image_0").is_dir() and not (seq / "image_2").exists()
    written = cv2.imread(str(seq / "image_0" / "000000.png"), cv2.IMREAD_UNCHANGED)
    original = cv2.imread(str(src / "mav0" / "cam0" / "data" / f"{ns[0]}.png"), cv2.IMREAD_UNCHANGED)
    assert written.shape == original.shape and written.ndim == 2
    assert np.abs(written.astype(int) - original).mean() > 5  # k1 = -0.28 moves pixels visibly
    assert json.loads((seq / "convert.json").read_text())["undistorted"] is True


def test_euroc_reader_names_an_unparseable_row(tmp_path):
    src = euroc_tree(tmp_path, [1403715525000000000, 1403715525050000000])
    csv = src / "mav0" / "cam0" / "data.csv"
    csv.write_text(csv.read_text().replace("1403715525050000000,", "14037155x5050000000,"))
    with pytest.raises(FormatError, match=r"data\.csv:3: .* is not a time stamp"):
        read_euroc(src)


# --- Malaga ---------------------------------------------------------------------------------------

CALIB = """# rectified stereo
[CAMERA_PARAMS_LEFT]
resolution = [{w} {h}]
cx = {cx}
cy = {cy}
fx = {f}
fy = {f}
dist = [0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00 0.000000e+00]    // The order is: [K1 K2 T1 T2 K3]
[CAMERA_PARAMS_RIGHT]
resolution = [{w} {h}]
cx = {cx}
cy = {cy}
fx = {f}
fy = {f}
[CAMERA_PARAMS_LEFT2RIGHT_POSE]
translation_only = [1.194710e-01 0.000000e+00 0.000000e+00]
"""


def malaga_tree(tmp_path: Path, n=6, size=(96, 128), latlon=False) -> Path:
    folder = tmp_path / "malaga-urban-dataset-extract-03"
    images = folder / "malaga-urban-dataset-extract-03_rectified_128x96_Images"
    images.mkdir(parents=True)
    t0 = 1261228749.918590
    for i in range(n):
        t = f"{t0 + 0.05 * i:.6f}"
        cv2.imwrite(str(images / f"img_CAMERA1_{t}_left.jpg"), textured(*size, seed=i))
        cv2.imwrite(str(images / f"img_CAMERA1_{t}_right.jpg"), textured(*size, seed=100 + i))
    (folder / "camera_params_rectified_a=0_128x96.txt").write_text(CALIB.format(w=size[1], h=size[0], cx=64.3, cy=47.6, f=99.4))
    lat0, lon0 = np.radians(36.7), np.radians(-4.4)
    rows = []
    for k in range(5):
        if latlon:
            rows.append(f"{t0 + 0.1 * k:.6f} {lat0 + np.radians(1e-4) * k:.12f} {lon0:.12f} 60.0 1 8 3.0 0.0")
        else:
            rows.append(f"{t0 + 0.1 * k:.6f} 0.6 -0.07 60.0 1 8 3.0 0.0 {100 + 0.3 * k} {200 + 0.1 * k} 5.0 12")
    header = "% Time Lat Lon Alt fix #sats speed dir" + ("" if latlon else " Local_X Local_Y Local_Z rawlog_ID")
    (folder / "malaga-urban-dataset-extract-03_all-sensors_GPS.txt").write_text(header + "\n" + "\n".join(rows) + "\n")
    return folder


def test_malaga_reader_pairs_stereo_reads_gps_and_crops_to_kitti_aspect(tmp_path):
    rec = read_malaga(malaga_tree(tmp_path))
    assert len(rec) == 6 and rec.baseline == pytest.approx(0.119471)
    np.testing.assert_allclose(np.diff(rec.stamps), 0.05, atol=1e-6)
    np.testing.assert_allclose(rec.gps[:, 1:3], [[0.3 * k, 0.1 * k] for k in range(5)], atol=1e-9)  # Local_X/Y from the first fix
    top, left, (h, w) = rec.crop
    assert (h, w) == (round(128 * 376 / 1241), 128) and top == (96 - h) // 2 and left == 0
    out = tmp_path / "kitti"
    info = write_kitti_sequence(rec, out, "03", progress=False)
    assert info["size"] == [h, w] and info["stereo"]
    back = read_kitti(out, "03")
    assert back.camera.K[1, 2] == pytest.approx(47.6 - top) and back.baseline == pytest.approx(0.119471)
    assert cv2.imread(str(out / "sequences" / "03" / "image_3" / "000005.png")).shape == (h, w, 3)
    np.testing.assert_allclose(np.loadtxt(out / "gps" / "03.txt")[:, 0], 0.1 * np.arange(5), atol=1e-6)


def test_malaga_gps_from_latitude_and_longitude_in_radians(tmp_path):
    rec = read_malaga(malaga_tree(tmp_path, latlon=True))
    a, e2, lat = 6378137.0, 6.69437999014e-3, np.radians(36.7)
    meridian = a * (1 - e2) / (1 - e2 * np.sin(lat) ** 2) ** 1.5  # metres per radian of latitude
    np.testing.assert_allclose(rec.gps[1:, 2], meridian * np.radians(1e-4) * np.arange(1, 5), rtol=1e-4)
    np.testing.assert_allclose(rec.gps[:, 1], 0, atol=1e-3)


def test_malaga_reader_drops_and_counts_an_unpaired_image(tmp_path):
    folder = malaga_tree(tmp_path)
    right = sorted(next(folder.glob("*_Images")).glob("*_right.jpg"))[2]
    right.unlink()
    rec = read_malaga(folder)
    assert len(rec) == 5 and rec.dropped == 1 and right.name.replace("right", "left") in rec.notes[0]


def test_malaga_calibration_in_the_other_section_names_and_two_resolutions(tmp_path):
    """[CAMERA_LEFT] and pose_quaternion, as some extracts write it; an 800x600 copy beside the 1024x768 one."""
    folder = malaga_tree(tmp_path)
    calib = next(folder.glob("camera_params_rectified*.txt"))
    text = calib.read_text().replace("CAMERA_PARAMS_", "CAMERA_").replace("translation_only = [1.194710e-01 0.000000e+00 0.000000e+00]",
                                                                         "pose_quaternion = [0.119471 0.000000 0.000000 1.0 0.0 0.0 0.0]")
    calib.unlink()
    (folder / "camera_params_rectified_a=0_1024x768.txt").write_text(text)
    (folder / "camera_params_rectified_a=0_800x600.txt").write_text(text.replace("99.4", "77.0"))
    images = next(folder.glob("*_Images"))
    images.rename(folder / "malaga-urban-dataset-extract-03_rectified_1024x768_Images")
    (folder / "malaga-urban-dataset-extract-03_rectified_800x600_Images").mkdir()
    rec = read_malaga(folder)
    assert rec.baseline == pytest.approx(0.119471) and rec.camera.K[0, 0] == pytest.approx(99.4) and len(rec) == 6


# --- mocap, image folders, videos -----------------------------------------------------------------

def test_mocap_csv_with_named_columns_and_body_to_camera(tmp_path):
    frames_dir = tmp_path / "helmet"
    frames_dir.mkdir()
    stamps = np.round(100.0 + np.arange(12) / 30, 6)  # as the file names write them
    for i, t in enumerate(stamps):
        cv2.imwrite(str(frames_dir / f"{t:.6f}.png"), textured(32, 48, seed=i))
    R = Rotation.from_euler("y", np.linspace(0, 0.5, 13)[:, None]).as_quat()
    t_mocap = np.round(99.99 + np.arange(13) / 30, 9)
    rows = ["frame,stamp_ns,px,py,pz,rx,ry,rz,rw"] + [f"{k},{int(round(t * 1e9))},{1000 * k},{0},{-20 * k},{q[0]},{q[1]},{q[2]},{q[3]}"
                                                     for k, (t, q) in enumerate(zip(t_mocap, R))]
    (tmp_path / "vicon.csv").write_text("\n".join(rows) + "\n")
    cols = MocapColumns.parse("time=stamp_ns,x=px,y=py,z=pz,qx=rx,qy=ry,qz=rz,qw=rw,time_scale=1e-9,position_scale=1e-3")
    T_BC = np.eye(4)
    T_BC[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # camera looks along the body's x axis
    T_BC[:3, 3] = [0.1, 0, 0.2]
    rec = read_mocap(read_image_folder(frames_dir, fov=90.0), tmp_path / "vicon.csv", T_BC, cols)
    k = 4  # frame 4 at 100 + 4/30 lies 0.3 of the way from mocap sample 4 to sample 5
    u = (stamps[k] - t_mocap[k]) * 30
    assert u == pytest.approx(0.3, abs=1e-4)
    T_WB = np.eye(4)
    T_WB[:3, :3] = quat_to_matrix_by_hand(slerp_by_hand(R[k], R[k + 1], u))
    T_WB[:3, 3] = [(k + u) * 1.0, 0, -0.02 * (k + u)]
    np.testing.assert_allclose(rec.poses[k], T_WB @ T_BC, atol=1e-6)
    assert rec.camera.K[0, 0] == pytest.approx(24.0)  # 48 px wide, 90 degrees: f = 24 / tan(45)
    assert len(rec.every(6)) == 2


def test_mocap_csv_lost_track_names_the_line(tmp_path):
    (tmp_path / "m.csv").write_text("time,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0.1,0,0,0,,,,\n")
    from clvo.recordings.readers import read_mocap_csv

    with pytest.raises(FormatError, match=r"m\.csv:3: .*lost track"):
        read_mocap_csv(tmp_path / "m.csv")


def test_image_folder_of_mixed_sizes_is_refused_naming_the_file(tmp_path):
    folder = tmp_path / "imgs"
    folder.mkdir()
    for i, size in enumerate([(32, 48), (32, 48), (40, 48)]):
        cv2.imwrite(str(folder / f"frame_{i}.png"), textured(*size, seed=i))
    rec = read_image_folder(folder, fov=60.0, fps=10)
    assert rec.stamps.tolist() == pytest.approx([0.0, 0.1, 0.2])
    with pytest.raises(FormatError, match=r"frame_2\.png: is 48x40, but the sequence's images are 48x32"):
        write_kitti_sequence(rec, tmp_path / "out", "00", progress=False)
    assert not (tmp_path / "out" / "sequences" / "00").exists()  # nothing half-written


def test_video_conversion_with_resize_and_every(tmp_path):
    path = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (64, 48))
    frames = [np.full((48, 64, 3), 10 * i, np.uint8) for i in range(12)]
    for f in frames:
        writer.write(f)
    writer.release()
    rec = read_video(path, K=np.array([[50.0, 0, 31.5], [0, 50.0, 23.5], [0, 0, 1]]))
    assert len(rec) == 12 and rec.stamps[1] == pytest.approx(1 / 30)
    out = tmp_path / "kitti"
    assert main(["convert", "--from", "video", str(path), "--out", str(out), "--every", "3", "--size", "24x32",
                 "--intrinsics", "50", "50", "31.5", "23.5", "--no-progress"]) == 0
    back = read_kitti(out, "00")
    assert len(back) == 4
    np.testing.assert_allclose(back.stamps, [0, 0.1, 0.2, 0.3], atol=1e-6)
    np.testing.assert_allclose(back.camera.K, [[25.0, 0, 15.5], [0, 25.0, 11.5], [0, 0, 1]])  # half size, centres on centres
    for (_, img), i in zip(back.frames.frames(), (0, 3, 6, 9)):
        assert abs(float(img.mean()) - 10 * i) < 3  # MJPG is lossy; the frames are the right ones


def test_video_that_cannot_be_opened(tmp_path, capsys):
    (tmp_path / "broken.mp4").write_bytes(b"not a video at all")
    assert main(["convert", "--from", "video", str(tmp_path / "broken.mp4"), "--out", str(tmp_path / "o"), "--fov", "60"]) == 2
    err = capsys.readouterr().err
    assert "broken.mp4: cannot be opened as a video" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_camera_resize_maps_pixel_centres():
    cam = Camera(np.array([[100.0, 0, 63.5], [0, 100.0, 47.5], [0, 0, 1]]), (96, 128)).resized((48, 64))
    np.testing.assert_allclose(cam.K, [[50, 0, 31.5], [0, 50, 23.5], [0, 0, 1]])


def test_convert_refuses_to_overwrite(tmp_path, capsys):
    src = tum_tree(tmp_path, read_tum(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt")).stamps[10:14] + 0.001)
    args = ["convert", "--from", "tum", str(src), "--out", str(tmp_path / "k"), "--no-progress"]
    assert main(args) == 0
    before = read_kitti_poses(tmp_path / "k" / "poses" / "00.txt").poses
    assert main(args) == 2
    assert "already holds a sequence" in capsys.readouterr().err
    assert np.array_equal(read_kitti_poses(tmp_path / "k" / "poses" / "00.txt").poses, before)


def test_euroc_csv_reader_agrees_with_the_reader():
    traj = read_euroc_csv(shared("tum_euroc", "V102_groundtruth.csv"))
    assert traj.stamps[0] == pytest.approx(1403715524.907143168)


def test_convert_from_mocap_on_the_command_line(tmp_path):
    frames_dir = tmp_path / "helmet"
    frames_dir.mkdir()
    for i in range(6):
        cv2.imwrite(str(frames_dir / f"f{i:03d}.png"), textured(32, 48, seed=i))
    (tmp_path / "times.txt").write_text("".join(f"{0.2 * i:.3f}\n" for i in range(6)))
    (tmp_path / "m.csv").write_text("time,x,y,z,qx,qy,qz,qw\n" + "".join(f"{0.1 * k:.2f},{0.1 * k},0,0,0,0,0,1\n" for k in range(-1, 13)))
    (tmp_path / "T_BC.txt").write_text("0 0 1 0.1\n-1 0 0 0\n0 -1 0 0.2\n0 0 0 1\n")
    out = tmp_path / "k"
    assert main(["convert", "--from", "mocap", str(frames_dir), "--mocap", str(tmp_path / "m.csv"), "--times", str(tmp_path / "times.txt"),
                 "--body-to-camera", str(tmp_path / "T_BC.txt"), "--fov", "90", "--every", "2", "--max-gap", "0.15", "--out", str(out), "--no-progress"]) == 0
    poses = read_kitti_poses(out / "poses" / "00.txt").poses
    assert len(poses) == 3
    # the body moves 1 m/s along its x axis, which is the camera's z (forward); 0.4 s between kept frames
    np.testing.assert_allclose(poses[:, :3, 3], [[0, 0, 0], [0, 0, 0.4], [0, 0, 0.8]], atol=1e-9)
    np.testing.assert_allclose(poses[:, :3, :3], np.tile(np.eye(3), (3, 1, 1)), atol=1e-12)


def test_convert_says_where_frames_inside_a_ground_truth_gap_were_dropped(tmp_path, capsys):
    """Frames at 0.2 s, motion capture at 0.1 s with 0.4-0.6 s missing: the frames at 0.4 and 0.6 s
    are dropped, and the kept frames 1 and 2 are 0.6 s apart. convert says so, and convert.json's
    time_jumps holds it; with --every 2 the jump is mapped onto the frames that remain."""
    frames_dir = tmp_path / "helmet"
    frames_dir.mkdir()
    for i in range(8):
        cv2.imwrite(str(frames_dir / f"f{i:03d}.png"), textured(32, 48, seed=i))
    (tmp_path / "times.txt").write_text("".join(f"{0.2 * i:.3f}\n" for i in range(8)))
    rows = [k for k in range(-1, 16) if k not in (4, 5, 6)]
    (tmp_path / "m.csv").write_text("time,x,y,z,qx,qy,qz,qw\n" + "".join(f"{0.1 * k:.2f},{0.1 * k},0,0,0,0,0,1\n" for k in rows))
    base = ["convert", "--from", "mocap", str(frames_dir), "--mocap", str(tmp_path / "m.csv"), "--times", str(tmp_path / "times.txt"),
            "--fov", "90", "--max-gap", "0.15", "--no-progress"]
    assert main([*base, "--out", str(tmp_path / "k")]) == 0
    out = capsys.readouterr().out
    assert "1 jump(s)" in out and "1-2 (0.600 s, 2 dropped)" in out
    info = json.loads((tmp_path / "k" / "sequences" / "00" / "convert.json").read_text())
    assert info["frames"] == 6 and info["time_jumps"] == [{"after": 1, "seconds": pytest.approx(0.6), "dropped": 2}]
    assert main([*base, "--every", "2", "--out", str(tmp_path / "k2")]) == 0
    info = json.loads((tmp_path / "k2" / "sequences" / "00" / "convert.json").read_text())
    assert info["frames"] == 3 and info["time_jumps"] == [{"after": 0, "seconds": pytest.approx(0.8), "dropped": 2}]
    capsys.readouterr()
    assert main(["convert", "--from", "mocap", str(frames_dir), "--mocap", str(tmp_path / "m.csv"), "--times", str(tmp_path / "times.txt"),
                 "--fov", "90", "--max-gap", "0.5", "--no-progress", "--out", str(tmp_path / "k3")]) == 0
    assert "jump" not in capsys.readouterr().out


@pytest.mark.parametrize("layout,remove,named", [
    ("tum", "rgb.txt", "rgb.txt: no such file"),
    ("euroc", "mav0/cam0/sensor.yaml", "sensor.yaml: no such file"),
    ("malaga", "*_GPS.txt", "expected one GPS file"),
    ("folder", "*.png", "holds no .png or .jpg images"),
])
def test_a_missing_file_is_named_without_a_traceback(tmp_path, capsys, layout, remove, named):
    if layout == "tum":
        src = tum_tree(tmp_path, read_tum(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt")).stamps[10:13])
    elif layout == "euroc":
        src = euroc_tree(tmp_path, [1403715525000000000, 1403715525050000000])
    elif layout == "malaga":
        src = malaga_tree(tmp_path)
    else:
        src = tmp_path / "imgs"
        src.mkdir()
        cv2.imwrite(str(src / "a.png"), textured(16, 16, 0))
    for p in src.glob(remove):
        p.unlink()
    assert main(["convert", "--from", layout, str(src), "--out", str(tmp_path / "out"), "--fov", "60", "--fps", "10", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert named in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_frame_counter_names_are_not_time_stamps(tmp_path):
    folder = tmp_path / "imgs"
    folder.mkdir()
    for i in range(3):
        cv2.imwrite(str(folder / f"{i:06d}.png"), textured(16, 16, seed=i))
    with pytest.raises(ValueError, match="--fps"):
        read_image_folder(folder, fov=60)
    assert read_image_folder(folder, fov=60, fps=30).stamps[1] == pytest.approx(1 / 30)


def test_overwriting_a_sequence_removes_the_ground_truth_of_the_one_it_replaces(tmp_path):
    src = tum_tree(tmp_path, read_tum(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt")).stamps[10:14] + 0.001)
    out = tmp_path / "k"
    assert main(["convert", "--from", "tum", str(src), "--out", str(out), "--no-progress"]) == 0
    assert (out / "poses" / "00.txt").is_file()
    (src / "groundtruth.txt").unlink()
    assert main(["convert", "--from", "tum", str(src), "--out", str(out), "--no-progress", "--overwrite"]) == 0
    assert not (out / "poses" / "00.txt").exists() and not list(out.rglob("*.partial"))
