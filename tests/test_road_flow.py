"""The road's flow under a known motion (``clvo.evaluation.road_flow``, ``clvo flow-eval --unlabeled
--camera-height``): a score for flow on frames with poses and no flow labels."""

import json

import numpy as np
import pytest

from clvo.cli.main import main
from clvo.evaluation.road_flow import lane_ahead, pose_pitch, road_flow, road_flow_scores, road_pairs
from clvo.geometry.np_se3 import homogeneous, rotvec_to_matrix
from clvo.recordings.frames import FrameSpec
from clvo.recordings.readers.kitti import find_sequence, sequence_camera

from .conftest import shared

K = np.array([[110.0, 0.0, 95.5], [0.0, 120.0, 31.0], [0.0, 0.0, 1.0]])
SIZE = (64, 192)


def pitched(pitch: float) -> np.ndarray:
    """Camera-to-world rotation of a camera pitched ``pitch`` radians down (world y down, z ahead)."""
    return rotvec_to_matrix(np.array([-pitch, 0.0, 0.0]))


def test_road_flow_takes_a_road_pixel_where_the_motion_takes_its_point():
    height, pitch = 1.6, np.radians(2.0)
    R0 = pitched(pitch)
    T1 = homogeneous(R0 @ rotvec_to_matrix(np.array([0.0, np.radians(1.5), 0.0])), np.array([0.2, 0.0, 1.1]))
    T_1_2 = np.linalg.inv(homogeneous(R0, np.zeros(3))) @ T1
    flow = road_flow(K, T_1_2, SIZE, height, pitch)
    lane = lane_ahead(K, SIZE, height, pitch)
    assert lane.sum() > 200
    for v, u in np.argwhere(lane)[::97]:  # the ray through the pixel meets the road; the point is seen again from camera 2
        ray_w = R0 @ np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
        X_w = ray_w * height / ray_w[1]  # the road: world y = height below the first camera
        X_2 = np.linalg.inv(T1) @ np.append(X_w, 1.0)
        x = K @ X_2[:3]
        assert flow[v, u] == pytest.approx(x[:2] / x[2] - [u, v], abs=1e-9)


def test_lane_ahead_is_the_lane_between_its_distances():
    lane = lane_ahead(K, SIZE, 1.65, 0.0, near=5.0, far=20.0, half_width=1.5)
    rows = np.nonzero(lane.any(1))[0]
    assert rows.min() == np.ceil(K[1, 2] + K[1, 1] * 1.65 / 20.0) and rows.max() == SIZE[0] - 1  # 20 m ahead to the bottom row (6.4 m)
    far_row = rows.min()
    cols = np.nonzero(lane[far_row])[0]
    half = 1.5 * K[0, 0] / (K[1, 1] * 1.65 / (far_row - K[1, 2]))  # 1.5 m across at that row's distance, in pixels
    assert cols.min() >= K[0, 2] - half - 1e-9 and cols.max() <= K[0, 2] + half + 1e-9
    assert not lane[: int(K[1, 2]) + 1].any()  # nothing at or above the horizon


def test_pose_pitch_is_the_pitch_over_the_road_a_car_drives_along():
    pitch = np.radians(1.7)
    R = pitched(pitch)
    z = np.r_[0.0, 0.0, 1.0, 2.1, 3.0, 3.0, 4.2]  # a stop (3.0 twice) has no direction and is left out
    poses = np.stack([homogeneous(R, np.array([0.0, 0.0, zk])) for zk in z])
    assert pose_pitch(poses) == pytest.approx(pitch, abs=1e-9)
    assert np.isnan(pose_pitch(poses[:2]))


def test_scores_ratio_is_along_the_road_flow_and_zero_flow_scores_zero():
    roads = np.zeros((1, 4, 4, 2))
    roads[..., 1] = 2.0
    masks = np.ones((1, 4, 4), bool)
    half = roads * 0.5
    half[..., 0] = 3.0  # across the road's flow: not part of the ratio
    s = road_flow_scores(half, roads, masks)
    assert s["ratio"] == pytest.approx(0.5) and s["epe"] == pytest.approx(np.hypot(3.0, 1.0)) and s["pixels"] == 16
    assert road_flow_scores(np.zeros_like(roads), roads, masks)["ratio"] == 0.0
    assert road_flow_scores(roads, roads, ~masks)["pixels"] == 0


@pytest.fixture(scope="module")
def render(tmp_path_factory):
    out = tmp_path_factory.mktemp("road") / "r"
    assert main(["synth", "--preset", "randomized", "--seed", "920", "--sequences", "00", "--frames", "20", "--flow",
                 "--out", str(out), "--no-progress"]) == 0
    return out


def test_on_a_render_the_road_model_matches_the_true_flow_of_the_lane(render):
    from clvo.training.flow_pairs import load_flow_pairs

    height = json.loads((render / "manifest.json").read_text())["sequences"]["00"]["look"]["height_m"]
    files = find_sequence(render, "00")
    pairs = load_flow_pairs(render, ["00"], *SIZE, None, False, 0)
    roads, lanes = road_pairs(FrameSpec(*SIZE).camera(sequence_camera(files)).K, files.poses, [k for _, k in pairs.index], SIZE, height)
    lanes &= np.asarray(pairs.valid)
    assert lanes.sum() > 2000
    truth = road_flow_scores(np.asarray(pairs.flow), roads, lanes)
    assert truth["ratio"] == pytest.approx(1.0, abs=0.02) and truth["epe"] < 0.1
    wrong = road_flow_scores(np.asarray(pairs.flow), roads * 1.1, lanes)  # a camera height 10 % off reads 10 % off
    assert wrong["ratio"] == pytest.approx(1 / 1.1, abs=0.02)


def test_cli_adds_the_road_columns_with_the_camera_height(render, tmp_path):
    height = json.loads((render / "manifest.json").read_text())["sequences"]["00"]["look"]["height_m"]
    args = ["flow-eval", "--data", str(render), "--sequences", "00", "--unlabeled", "--size", "64x192", "--out", str(tmp_path)]
    assert main(args + ["--camera-height", f"{height}"]) == 0
    m = json.loads((tmp_path / "flow_metrics.json").read_text())
    assert m["camera_height_m"] == pytest.approx(height)
    assert m["methods"]["zero flow"]["road_ratio"] == 0.0
    dis = m["methods"]["DIS (medium)"]
    assert 0.7 < dis["road_ratio"] < 1.1 and dis["road_epe"] < m["methods"]["zero flow"]["road_epe"] / 2
    assert "road flow ratio" in (tmp_path / "flow_metrics.md").read_text()
    assert main(args + ["--camera-height", "0", "--overwrite"]) == 2
    assert main(["flow-eval", "--data", str(render), "--sequences", "00", "--size", "64x192", "--out", str(tmp_path / "b"),
                 "--camera-height", "1.6"]) == 2  # labelled pairs have their EPE: the road score is for --unlabeled


def test_cli_names_the_missing_calibration(render, tmp_path, capsys):
    import shutil

    root = tmp_path / "nocalib"
    shutil.copytree(render, root)
    (root / "sequences" / "00" / "calib.txt").unlink()
    assert main(["flow-eval", "--data", str(root), "--sequences", "00", "--unlabeled", "--size", "64x192", "--out", str(tmp_path / "o"),
                 "--camera-height", "1.6"]) == 2
    assert "calib.txt" in capsys.readouterr().err


def test_on_real_kitti_the_cascade_reads_the_road_closer_than_dis(tmp_path):
    """The shared clips at the prior's size: the committed prior's cascade reads the road's flow
    under the true motion (KITTI's camera 1.65 m up) with a lower error than OpenCV DIS, though its
    photometric error after warping is higher (benchmarks/flow_measures.py: on renders that score
    ranks DIS ahead of the true flow)."""
    root = shared("kitti_mini")
    assert main(["flow-eval", "--checkpoint", "weights/flownet2css_tiny_synth.pth.tar", "--data", str(root), "--sequences", "06", "01",
                 "--unlabeled", "--camera-height", "1.65", "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "flow_metrics.json").read_text())["methods"]
    css, dis = m["FlowNet2-CSS"], m["DIS (medium)"]
    assert css["road_epe"] < 0.9 * dis["road_epe"] and css["road_ratio"] > dis["road_ratio"]
    assert css["photometric"] > dis["photometric"]
