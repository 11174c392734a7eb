"""``clvo adapt``: the pose losses that need no ground truth, the adaptation loop on exact flow, and
the command on real and rendered frames."""

import dataclasses
import json

import numpy as np
import pytest
import torch

from clvo.adaptation.adapt import AdaptConfig, Correspondences, adapt
from clvo.adaptation.geometry import road_normal, road_px, sampson_px
from clvo.cli.main import main
from clvo.evaluation.absolute import ate, path_length_ratio
from clvo.geometry import pose_to_matrix
from clvo.training.predict import trajectory_from_relative

K = torch.tensor([[110.0, 0.0, 95.5], [0.0, 112.0, 31.5], [0.0, 0.0, 1.0]])


def _project(X: torch.Tensor) -> torch.Tensor:
    x = X @ K.T
    return x[..., :2] / x[..., 2:]


def _pose(t, euler) -> torch.Tensor:
    return pose_to_matrix(torch.tensor([[*t, *euler]], dtype=torch.float32))


def _moved(T: torch.Tensor, X2: torch.Tensor) -> torch.Tensor:
    """Points of frame t seen from frame t-1: X1 = R X2 + t."""
    return X2 @ T[0, :3, :3].T + T[0, :3, 3]


def test_sampson_is_zero_for_the_true_motion_whatever_its_scale_and_not_for_another():
    g = torch.Generator().manual_seed(0)
    X2 = torch.rand(1, 400, 3, generator=g) * torch.tensor([20.0, 6.0, 30.0]) + torch.tensor([-10.0, -3.0, 4.0])
    T = _pose([0.1, 0.02, 1.2], [0.004, 0.03, -0.002])
    p1, p2 = _project(_moved(T, X2)), _project(X2)
    assert sampson_px(T, p1, p2, K).max() < 1e-3
    T_long = T.clone()
    T_long[:, :3, 3] *= 3.0
    assert sampson_px(T_long, p1, p2, K).max() < 1e-3  # epipolar geometry has no scale
    assert sampson_px(_pose([0.1, 0.02, 1.2], [0.004, 0.05, -0.002]), p1, p2, K).mean() > 0.3  # 1 degree of yaw off
    assert sampson_px(_pose([0.6, 0.02, 1.0], [0.004, 0.03, -0.002]), p1, p2, K).mean() > 0.1  # another direction
    assert torch.isfinite(sampson_px(_pose([0.0, 0.0, 0.0], [0.004, 0.03, -0.002]), p1, p2, K)).all()  # a standstill stays finite


@pytest.mark.parametrize("pitch_deg", [0.0, 2.0])
def test_road_homography_fixes_the_metric_scale(pitch_deg):
    """Road points of a camera 1.6 m up, pitched down ``pitch_deg``: zero residual for the true
    motion and tilt, and a growing one as the translation's scale is off."""
    g = torch.Generator().manual_seed(1)
    p = np.radians(pitch_deg)
    world = torch.stack([torch.rand(300, generator=g) * 8 - 4, torch.full((300,), 1.6), torch.rand(300, generator=g) * 20 + 5], -1)
    c, s = np.cos(p), np.sin(p)
    R_wc = torch.tensor([[1.0, 0, 0], [0, c, s], [0, -s, c]], dtype=torch.float32)  # a camera looking down by p
    X2 = (world @ R_wc)[None]  # in the camera frame
    normal = road_normal(torch.tensor(p, dtype=torch.float32), torch.tensor(0.0))
    assert torch.allclose(X2[0] @ normal, torch.full((300,), 1.6), atol=1e-4)
    T = _pose([0.05, 0.0, 1.1], [0.002, 0.02, 0.0])
    p1, p2 = _project(_moved(T, X2)), _project(X2)
    assert road_px(T, p1, p2, K, normal, 1.6).max() < 1e-3
    errs = []
    for scale in (0.6, 0.8, 1.25):
        Ts = T.clone()
        Ts[:, :3, 3] *= scale
        errs.append(float(road_px(Ts, p1, p2, K, normal, 1.6).mean()))
    assert min(errs) > 0.2 and errs[0] > errs[1]


def _exact_correspondences(seq, n_pairs: int, features: torch.Tensor) -> Correspondences:
    """Correspondences from the renderer's exact flow (depth and poses) of the first pairs."""
    from clvo.synth.generate import flow_to_next

    poses, cam = seq.path.poses, seq.camera
    H, W = cam.height, cam.width
    v, u = np.mgrid[0:H, 0:W]
    cy = cam.K[1, 2]
    road = (v >= cy + 0.35 * (H - 1 - cy)) & (np.abs(u - (W - 1) / 2) <= 0.3 * W)
    rng = np.random.default_rng(0)
    p1s, p2s, ws, r1s, r2s, rws = [], [], [], [], [], []
    for k in range(n_pairs):
        hits = seq.renderer.cast(poses[k])
        flow, valid = flow_to_next(cam, hits, poses[k + 1])
        grid = np.stack([u, v], -1).astype(np.float32)
        for mask, n, (a, b, w) in ((valid, 800, (p1s, p2s, ws)), (valid & road, 400, (r1s, r2s, rws))):
            idx = np.flatnonzero(mask)
            idx = rng.choice(idx, min(n, len(idx)), replace=False)
            pts = np.zeros((n, 2), np.float32), np.zeros((n, 2), np.float32), np.zeros(n, np.float32)
            pts[0][: len(idx)] = grid.reshape(-1, 2)[idx]
            pts[1][: len(idx)] = (grid + flow).reshape(-1, 2)[idx]
            pts[2][: len(idx)] = 1
            a.append(pts[0]), b.append(pts[1]), w.append(pts[2])
    t = lambda x: torch.from_numpy(np.stack(x))
    return Correspondences(features, t(p1s), t(p2s), t(ws), t(r1s), t(r2s), t(rws), 1.0)


@pytest.mark.slow(18)
def test_adaptation_on_exact_flow_recovers_the_metric_trajectory():
    """A pose head that starts out wrong (random weights) learns the rendered drive's motion,
    scale included, from flow and the camera height alone."""
    from pathlib import Path

    from clvo.models import build_model, model_config
    from clvo.synth.generate import SequenceRenderer, preset_config

    cfg = preset_config("demo", ["00"], 120, height=64, width=192, seed=3)
    seq = SequenceRenderer(cfg, 0, 120, Path("unused"))
    start = 60  # moving by then
    sub = dataclasses.replace(seq.path, poses=seq.path.poses[start : start + 31])
    seq.path = sub
    torch.manual_seed(0)
    model = build_model(model_config("clvo", "tiny", freeze_flow=True))
    features = torch.randn(30, model.regressor.lstm.input_size) * 0.5
    c = _exact_correspondences(seq, 30, features)
    gt = np.linalg.inv(sub.poses[0]) @ sub.poses
    with torch.no_grad():
        rel0 = model.regressor(features[None])[0][0].double().numpy()
    log = adapt(model, c, seq.camera.K, AdaptConfig(steps=400, lr=5e-3, camera_height=1.65, anchor=0.0, fit_tilt=False), progress=False)
    with torch.no_grad():
        rel = model.regressor(features[None])[0][0].double().numpy()
    before, after = trajectory_from_relative(rel0), trajectory_from_relative(rel)
    # measured: loss 5.90 -> 0.57, ATE(Sim3) 0.10 m (at 2e-3: 1.25 and 0.16 m); the loss of the true poses is 0.045
    assert log["loss_after"]["total"] < 0.2 * log["loss_before"]["total"]
    assert ate(gt, after, "sim3")[0] < 0.25 * ate(gt, before, "sim3")[0]
    assert 0.9 < path_length_ratio(gt, after) < 1.1


def test_the_adaptation_budget_follows_the_clip_length():
    """Each pair is in about ``passes`` steps' stretches whatever the clip's length: a clip no longer
    than a stretch is whole in every step, a longer one gets proportionally more steps."""
    cfg = AdaptConfig()
    assert cfg.steps_for(50) == cfg.steps_for(64) == cfg.passes == 240
    assert cfg.steps_for(159) == 597 and cfg.steps_for(640) == 2400
    assert AdaptConfig(steps=5).steps_for(159) == 5
    with pytest.raises(ValueError, match="passes"):
        AdaptConfig(passes=0).steps_for(10)


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    from .helpers import tiny_checkpoint

    d = tmp_path_factory.mktemp("ck")
    return tiny_checkpoint(d / "tiny.ckpt", cache_dir=d / "cache")


def test_clvo_adapt_writes_a_checkpoint_infer_reads_and_reports_ground_truth(tiny_checkpoint, tmp_path, capsys):
    from .conftest import shared

    src = shared("kitti_mini", "sequences", "06")
    out = tmp_path / "adapted"
    assert main(["adapt", "--checkpoint", str(tiny_checkpoint), "--from", "kitti", str(src), "--out", str(out), "--steps", "3",
                 "--no-progress", "--device", "cpu"]) == 0
    log = json.loads((out / "adapt.json").read_text())
    assert log["pairs"] == 50 and log["steps"] == 3 and set(log["ground_truth"]) == {"before", "after"} and log["device"] == "cpu"
    assert "ATE(Sim3)" in capsys.readouterr().out
    assert main(["infer", "--checkpoint", str(out / "adapted.ckpt"), "--from", "kitti", str(src), "--out", str(tmp_path / "t.txt")]) == 0
    after = np.loadtxt(out / "after.txt")
    np.testing.assert_allclose(np.loadtxt(tmp_path / "t.txt"), after, atol=1e-4)  # infer runs the adapted weights
    # before.txt and after.txt come from the cascade's features of the adaptation's one pass: as infer's frames, chunked
    assert main(["infer", "--checkpoint", str(tiny_checkpoint), "--from", "kitti", str(src), "--out", str(tmp_path / "b.txt")]) == 0
    np.testing.assert_allclose(np.loadtxt(tmp_path / "b.txt"), np.loadtxt(out / "before.txt"), atol=1e-4)
    again = ["adapt", "--checkpoint", str(tiny_checkpoint), "--from", "kitti", str(src), "--out", str(out), "--steps", "1", "--no-progress"]
    capsys.readouterr()
    assert main(again) == 2 and "--overwrite" in capsys.readouterr().err  # an earlier adaptation is not replaced silently
    assert json.loads((out / "adapt.json").read_text())["steps"] == 3
    assert main([*again, "--overwrite"]) == 0 and json.loads((out / "adapt.json").read_text())["steps"] == 1
    assert not np.allclose(np.loadtxt(out / "before.txt"), after, atol=1e-6)
    log = json.loads((out / "adapt.json").read_text())
    assert log["config"]["road_tilt"] == "travel" and log["config"]["road_align"] and "travel_pitch_deg" in log and "road_aligned_share" in log
    assert main([*again, "--overwrite", "--level", "--no-road-align"]) == 0
    log = json.loads((out / "adapt.json").read_text())
    assert log["config"]["road_tilt"] == "level" and not log["config"]["road_align"] and "travel_pitch_deg" not in log


def test_clvo_adapt_bad_input(tiny_checkpoint, tmp_path, capsys):
    args = ["adapt", "--checkpoint", str(tiny_checkpoint), "--images", str(tmp_path), "--out", str(tmp_path / "o")]
    assert main(args + ["--camera-height", "tall"]) == 2
    assert "--camera-height must be metres" in capsys.readouterr().err
    assert main(args + ["--steps", "0"]) == 2
    assert "--steps" in capsys.readouterr().err
    assert main(args + ["--passes", "0"]) == 2
    assert "--passes" in capsys.readouterr().err
    assert main(args + ["--device", "cuda:99"]) == 2
    assert "no such CUDA device" in capsys.readouterr().err
    assert main(args + ["--device", "potato"]) == 2
    assert "not a torch device" in capsys.readouterr().err
    import cv2

    video = tmp_path / "v.mp4"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10, (192, 64))
    for k in range(4):
        writer.write(np.full((64, 192, 3), 40 * k, np.uint8))
    writer.release()
    video_args = ["adapt", "--checkpoint", str(tiny_checkpoint), "--video", str(video), "--out", str(tmp_path / "o")]
    assert main(video_args) == 2  # the losses need the camera: no silent default field of view
    assert "--fov" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_a_slim_float16_checkpoint_predicts_as_the_full_one(tiny_checkpoint, tmp_path):
    """The shipped model's format: float16 weights without training state, read by load_trained as float32."""
    from clvo.training.checkpoint import export_checkpoint, load_trained
    from clvo.training.predict import predict_relative

    half = export_checkpoint(tiny_checkpoint, tmp_path / "half.ckpt", half=True)
    assert half.stat().st_size < 0.6 * tiny_checkpoint.stat().st_size
    frames = np.random.default_rng(0).integers(0, 255, (6, 64, 192, 3), dtype=np.uint8)
    (full, norm, _), (small, norm16, _) = load_trained(tiny_checkpoint), load_trained(half)
    assert next(small.parameters()).dtype == torch.float32
    a, b = predict_relative(full, frames, norm), predict_relative(small, frames, norm16)
    assert np.abs(a - b).max() < 1e-2 * np.abs(a).max() + 1e-4
