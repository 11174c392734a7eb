"""ATE with none / SE(3) / Sim(3) alignment and RPE, against evo (GPL: a dev extra, run here only)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.evaluation import ate, cdf, distance_pairs, frame_pairs, rpe, umeyama
from clvo.evaluation.align import align_trajectory
from clvo.evaluation.association import associate
from clvo.io import read_euroc_csv, read_kitti_poses, read_tum

from .conftest import shared
from .helpers import car_path, noisy_estimate

evo_metrics = pytest.importorskip("evo.core.metrics", reason="evo (dev extra) is needed to cross-check ATE/RPE")
from evo.core.trajectory import PosePath3D  # noqa: E402


def evo_ape(gt, est, align=False, scale=False):
    ref, e = PosePath3D(poses_se3=list(gt)), PosePath3D(poses_se3=list(est))
    if align or scale:
        e.align(ref, correct_scale=scale)
    m = evo_metrics.APE(evo_metrics.PoseRelation.translation_part)
    m.process_data((ref, e))
    return m.get_statistic(evo_metrics.StatisticsType.rmse)


def evo_rpe(gt, est, relation, delta=1):
    ref, e = PosePath3D(poses_se3=list(gt)), PosePath3D(poses_se3=list(est))
    m = evo_metrics.RPE(relation, delta=delta, delta_unit=evo_metrics.Unit.frames, all_pairs=False)
    m.process_data((ref, e))
    return m.get_statistic(evo_metrics.StatisticsType.rmse)


@pytest.fixture(scope="module")
def kitti10():
    gt = read_kitti_poses(shared("kitti_poses", "10.txt")).poses
    est = read_kitti_poses(shared("results", "kitti_odom_eval_example_1", "10.txt")).poses
    return gt, est


@pytest.mark.parametrize("alignment, align, scale", [("none", False, False), ("se3", True, False), ("sim3", True, True)])
def test_ate_equals_evo_ape_on_kitti(kitti10, alignment, align, scale):
    gt, est = kitti10
    ours, _ = ate(gt, est, alignment)
    assert ours == pytest.approx(evo_ape(gt, est, align, scale), rel=1e-6)


@pytest.mark.parametrize("alignment, align, scale", [("se3", True, False), ("sim3", True, True)])
def test_ate_equals_evo_ape_on_scaled_synthetic_drift(alignment, align, scale):
    gt = car_path(600, seed=9)
    est = noisy_estimate(gt, seed=10, scale=0.7)
    ours, _ = ate(gt, est, alignment)
    assert ours == pytest.approx(evo_ape(gt, est, align, scale), rel=1e-6)


def test_rpe_equals_evo_rpe(kitti10):
    gt, est = kitti10
    for delta in (1, 10):
        r = rpe(gt, est, frame_pairs(len(gt), delta, all_pairs=False))
        assert r.trans_rmse == pytest.approx(evo_rpe(gt, est, evo_metrics.PoseRelation.translation_part, delta), rel=1e-6)
        assert r.rot_rmse == pytest.approx(evo_rpe(gt, est, evo_metrics.PoseRelation.rotation_angle_deg, delta), rel=1e-6)


def test_ate_tum_with_association_equals_evo():
    from evo.core import sync
    from evo.tools import file_interface

    g, e = shared("tum_euroc", "freiburg1_xyz-groundtruth.txt"), shared("tum_euroc", "freiburg1_xyz-rgbdslam.txt")
    ref, est = associate(read_tum(g), read_tum(e))
    ours, _ = ate(ref.poses, est.poses, "se3")
    eref, eest = sync.associate_trajectories(file_interface.read_tum_trajectory_file(str(g)), file_interface.read_tum_trajectory_file(str(e)))
    assert len(ref) == eref.num_poses
    eest.align(eref)
    m = evo_metrics.APE(evo_metrics.PoseRelation.translation_part)
    m.process_data((eref, eest))
    assert ours == pytest.approx(m.get_statistic(evo_metrics.StatisticsType.rmse), rel=1e-6)


def test_euroc_ground_truth_with_tum_estimate_associates():
    gt = read_euroc_csv(shared("tum_euroc", "V102_groundtruth.csv"))
    est = read_tum(shared("tum_euroc", "V102.txt"))
    ref, e = associate(gt, est)
    assert len(e) > 0.9 * len(est)
    assert np.abs(ref.stamps - e.stamps).max() <= 0.01
    rmse, _ = ate(ref.poses, e.poses, "sim3")
    assert rmse < 0.5  # a working VIO estimate on a 3 x 3 m room


def test_umeyama_recovers_a_known_similarity():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(100, 3)) * 10
    R = Rotation.from_rotvec([0.3, -1.2, 0.5]).as_matrix()
    t, c = np.array([5.0, -2.0, 1.0]), 2.5
    y = c * x @ R.T + t
    R2, t2, c2 = umeyama(x, y, with_scale=True)
    np.testing.assert_allclose(R2, R, atol=1e-12)
    np.testing.assert_allclose(t2, t, atol=1e-10)
    assert c2 == pytest.approx(c, rel=1e-12)
    aligned, info = align_trajectory(np.tile(np.eye(4), (100, 1, 1)) + 0, np.tile(np.eye(4), (100, 1, 1)), "none")
    assert info["scale"] == 1.0


def test_rpe_by_metres_equals_a_loop():
    gt = car_path(300, seed=4, speed=0.9, stop=(100, 130))
    est = noisy_estimate(gt, seed=6)
    pairs = distance_pairs(gt, 10.0)
    steps = np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1)
    dist = np.concatenate([[0], np.cumsum(steps)])
    expected = []
    for i in range(len(gt)):
        for j in range(i, len(gt)):
            if dist[j] - dist[i] >= 10.0:
                expected.append((i, j))
                break
    assert pairs.tolist() == [list(p) for p in expected]
    r = rpe(gt, est, pairs)
    assert np.all(r.trans >= 0) and len(r.trans) == len(expected)


def test_cdf_is_sorted_and_reaches_one():
    x, y = cdf(np.array([3.0, 1.0, 2.0]))
    assert x.tolist() == [1.0, 2.0, 3.0] and y.tolist() == pytest.approx([1 / 3, 2 / 3, 1.0])
