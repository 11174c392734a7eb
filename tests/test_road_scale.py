"""``clvo infer --camera-height`` and ``--refine``: each step's length read off the road
(``clvo.adaptation.road_scale``) and each pair's rotation and direction refined on the flow
(``clvo.adaptation.pose_refinement``), on exact correspondences and on the shared real highway clip."""

import numpy as np
import pytest
import torch

from clvo.adaptation.adapt import Correspondences
from clvo.adaptation.config import AdaptConfig
from clvo.adaptation.pose_refinement import refine_poses
from clvo.adaptation.road_scale import road_lengths, road_scaled
from clvo.cli.main import main
from clvo.geometry import pose_to_matrix

K = np.array([[110.0, 0.0, 95.5], [0.0, 112.0, 31.5], [0.0, 0.0, 1.0]])
HEIGHT = 1.6


def _road_pairs(rels: np.ndarray, points: int = 300, seed: int = 0) -> Correspondences:
    """Exact road correspondences of a camera ``HEIGHT`` m above a flat road, level, for each
    relative pose of ``rels`` (P, 6): pixels of frame t-1 and where they are in frame t."""
    g = torch.Generator().manual_seed(seed)
    Kt = torch.as_tensor(K, dtype=torch.float32)
    r1, r2 = [], []
    for rel in rels:
        X2 = torch.stack([torch.rand(points, generator=g) * 8 - 4, torch.full((points,), HEIGHT), torch.rand(points, generator=g) * 15 + 5], -1)
        T = pose_to_matrix(torch.tensor(rel[None], dtype=torch.float32))[0]
        X1 = X2 @ T[:3, :3].T + T[:3, 3]  # X1 = R X2 + t
        proj = lambda X: (X @ Kt.T)[:, :2] / (X @ Kt.T)[:, 2:]  # noqa: E731
        r1.append(proj(X1)), r2.append(proj(X2))
    P = len(rels)
    none = torch.zeros(P, 1, 2)
    return Correspondences(torch.zeros(P, 1), none, none, torch.zeros(P, 1), torch.stack(r1), torch.stack(r2), torch.ones(P, points), 1.0)


def test_the_road_gives_each_steps_length_whatever_the_model_said():
    truth = np.array([[0.02, 0.0, 1.1, 0.002, 0.03, 0.0], [0.0, 0.01, 0.45, 0.0, -0.01, 0.001], [0.01, 0.0, 0.0, 0.0, 0.0, 0.0],
                      [0.05, 0.0, 2.4, 0.0, 0.05, 0.0]])
    truth[2, :3] = [0.0, 0.0, 0.0]  # a stop: the road stands still
    c = _road_pairs(truth)
    model = truth.copy()
    model[:, :3] *= np.array([0.5, 1.8, 1.0, 0.7])[:, None]  # right direction and rotation, wrong lengths
    model[2, :3] = [0.0, 0.0, 0.3]  # a model that reads a stop as creeping forward
    lengths = road_lengths(model, c, K, 0.0, AdaptConfig(camera_height=HEIGHT))
    np.testing.assert_allclose(lengths[[0, 1, 3]], np.linalg.norm(truth[[0, 1, 3], :3], axis=1), rtol=0.01)
    assert lengths[2] < 0.01
    wrong_height = road_lengths(model, c, K, 0.0, AdaptConfig(camera_height=2 * HEIGHT))
    np.testing.assert_allclose(wrong_height[[0, 1, 3]], 2 * lengths[[0, 1, 3]], rtol=0.02)  # the scale is the camera height's
    c.rw[1, 10:] = 0  # a pair whose road has too few points has no length of its own
    assert np.isnan(road_lengths(model, c, K, 0.0, AdaptConfig(camera_height=HEIGHT))[1])


def test_refinement_brings_a_wrong_rotation_and_direction_to_the_flows():
    """Exact correspondences of scattered points under known motions; the model's poses are off by
    a degree of yaw and a sideways direction: the epipolar refinement brings both back, and leaves
    the length alone (the epipolar error has no scale)."""
    g = torch.Generator().manual_seed(3)
    truth = np.array([[0.02, 0.0, 1.0, 0.002, 0.03, 0.0], [0.0, 0.01, 0.6, 0.0, -0.02, 0.001]])
    Kt = torch.as_tensor(K, dtype=torch.float32)
    p1, p2 = [], []
    for rel in truth:
        X2 = torch.rand(500, 3, generator=g) * torch.tensor([20.0, 6.0, 30.0]) + torch.tensor([-10.0, -3.0, 4.0])
        T = pose_to_matrix(torch.tensor(rel[None], dtype=torch.float32))[0]
        proj = lambda X: (X @ Kt.T)[:, :2] / (X @ Kt.T)[:, 2:]  # noqa: E731
        p1.append(proj(X2 @ T[:3, :3].T + T[:3, 3])), p2.append(proj(X2))
    c = Correspondences(torch.zeros(2, 1), torch.stack(p1), torch.stack(p2), torch.ones(2, 500), *(torch.zeros(2, 1, 2),) * 2, torch.zeros(2, 1), 1.0)
    model = truth.copy()
    model[:, 4] += np.radians(1.0)  # a degree of yaw
    model[:, 0] += 0.15  # and a step sideways
    out = refine_poses(model, c, K, steps=300, lr=1e-3)
    assert np.abs(out[:, 3:] - truth[:, 3:]).max() < np.radians(0.1)
    unit = lambda t: t / np.linalg.norm(t, axis=1, keepdims=True)  # noqa: E731
    assert np.degrees(np.arccos(np.clip((unit(out[:, :3]) * unit(truth[:, :3])).sum(1), -1, 1))).max() < 2.0  # Adam moves t about lr a step
    assert np.degrees(np.arccos(np.clip((unit(model[:, :3]) * unit(truth[:, :3])).sum(1), -1, 1))).min() > 5.0
    np.testing.assert_allclose(np.linalg.norm(out[:, :3], axis=1), np.linalg.norm(model[:, :3], axis=1), rtol=0.05)


def test_the_running_median_keeps_a_steady_scale_through_outliers_and_gaps():
    rel = np.tile([[0.0, 0.0, 1.0, 0.0, 0.01, 0.0]], (7, 1))
    lengths = np.array([2.0, 2.0, 9.0, np.nan, 2.0, 2.0, 2.0])  # one wild reading, one pair without a road
    out, gain = road_scaled(rel, lengths, 5)
    np.testing.assert_allclose(gain, 2.0)
    np.testing.assert_allclose(out[:, 2], 2.0)
    np.testing.assert_array_equal(out[:, 3:], rel[:, 3:])  # rotation untouched
    _, raw = road_scaled(rel, lengths, 1)
    assert raw[2] == 9.0 and raw[3] == 1.0  # one pair: its own reading, or the model's where it has none
    _, none = road_scaled(rel, np.full(7, np.nan), 5)
    np.testing.assert_array_equal(none, 1.0)


@pytest.mark.slow(20)
def test_clvo_infer_camera_height_gives_the_shipped_model_the_real_highways_scale(tmp_path, capsys):
    """The shared KITTI 01 clip (a motorway ramp), which the shipped model reads at two thirds of its
    path length: with the road's scale it reads it near its length, and stamps come with TUM output."""
    from pathlib import Path

    from clvo.evaluation.absolute import ate, path_length_ratio
    from clvo.io import read_kitti_poses, read_tum

    from .conftest import shared

    src = shared("kitti_mini", "sequences", "01")
    gt = read_kitti_poses(shared("kitti_mini", "poses", "01.txt")).poses
    ck = str(Path(__file__).resolve().parents[1] / "weights" / "clvo_tiny_synth.ckpt")
    base = ["infer", "--checkpoint", ck, "--from", "kitti", str(src), "--no-progress", "--device", "cpu"]
    assert main([*base, "--out", str(tmp_path / "own.txt")]) == 0
    assert main([*base, "--out", str(tmp_path / "road.txt"), "--camera-height", "1.65"]) == 0
    assert "read off the road 1.65 m below" in capsys.readouterr().out
    own = path_length_ratio(gt, read_kitti_poses(tmp_path / "own.txt").poses)
    road = path_length_ratio(gt, read_kitti_poses(tmp_path / "road.txt").poses)
    # measured 2026-12-25, its frames brought to its training exposure: 0.663 as the model reads it, 0.801 with
    # the road's scale (adapt: 0.976); before the exposure 0.538 and 0.831
    assert own < 0.75 and 0.75 < road < 1.25
    assert main([*base, "--out", str(tmp_path / "refined.txt"), "--camera-height", "1.65", "--refine"]) == 0
    assert "refined on the flow (100 steps)" in capsys.readouterr().out
    refined = read_kitti_poses(tmp_path / "refined.txt").poses
    # measured: ATE after Sim(3) 1.098 m with the road's scale, 0.663 refined first (the model's yaw falls short in the ramp's turn)
    assert ate(gt, refined, "sim3")[0] < 0.8 * ate(gt, read_kitti_poses(tmp_path / "road.txt").poses, "sim3")[0]
    assert 0.75 < path_length_ratio(gt, refined) < 1.25
    assert main([*base, "--out", str(tmp_path / "road.tum"), "--camera-height", "1.65", "--out-format", "tum"]) == 0
    tum = read_tum(tmp_path / "road.tum")
    assert len(tum.stamps) == len(gt) and np.all(np.diff(tum.stamps) > 0)
    np.testing.assert_allclose(tum.positions, read_kitti_poses(tmp_path / "road.txt").poses[:, :3, 3], atol=1e-6)


def test_clvo_infer_camera_height_bad_input(tmp_path, capsys):
    from pathlib import Path

    ck = str(Path(__file__).resolve().parents[1] / "weights" / "clvo_tiny_synth.ckpt")
    args = ["infer", "--checkpoint", ck, "--images", str(tmp_path), "--out", str(tmp_path / "t.txt")]
    assert main([*args, "--camera-height", "tall"]) == 2 and "--camera-height" in capsys.readouterr().err
    assert main([*args, "--camera-height", "1.65", "--runtime", "onnx"]) == 2 and "PyTorch" in capsys.readouterr().err
    assert main([*args, "--refine", "--runtime", "onnx"]) == 2 and "PyTorch" in capsys.readouterr().err
