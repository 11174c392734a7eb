"""Optical flow: rendered ground truth with invalid pixels, the flow-pair data, FlowNet's
multi-scale loss, the KITTI flow metrics, NVIDIA-layout checkpoints of any width, and
``clvo pretrain-flow`` / ``clvo flow-eval`` end to end on a small rendered set."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from clvo.cli.main import main
from clvo.evaluation.flow import flow_errors, flow_to_color
from clvo.losses.multiscale import SCALE_WEIGHTS, multiscale_epe_loss
from clvo.models import FlowNet2CSS, load_flownet2, save_flownet2
from clvo.synth import SynthConfig, generate_dataset
from clvo.synth.generate import SequenceRenderer, flow_to_next
from clvo.synth.motion import car_path, jitter_path
from clvo.training.flow_pairs import FlowAugment, augment_pair, downsample_flow, load_flow_pairs, read_kitti_flow

ROOT = Path(__file__).resolve().parents[1]


def test_jitter_paths_spread_rotation_and_translation_around_the_street():
    base = car_path(400, seed=5)
    p = jitter_path(300, seed=5)
    rel = np.linalg.inv(p.poses[:-1]) @ p.poses[1:]
    angles = np.degrees(np.linalg.norm(Rotation.from_matrix(rel[:, :3, :3]).as_rotvec(), axis=1))
    base_rel = np.linalg.inv(base.poses[:-1]) @ base.poses[1:]
    base_angles = np.degrees(np.linalg.norm(Rotation.from_matrix(base_rel[:, :3, :3]).as_rotvec(), axis=1))
    assert np.percentile(angles, 90) > 2.0 > np.percentile(base_angles, 90)  # a few degrees, every axis
    sideways = np.abs(rel[:, 0, 3])
    assert np.percentile(sideways, 90) > 0.2 and np.abs(rel[:, 1, 3]).max() > 0.1
    # Every frame stays within about a metre of the street's centreline (the world is built there).
    d = np.linalg.norm(p.poses[:, None, [0, 2], 3] - p.centre[None, :, [0, 2]], axis=-1).min(1)
    assert d.max() < 2.0
    assert len(jitter_path(50, seed=1, base="walk")) == 50


def test_flow_marks_out_of_view_and_occluded_pixels_invalid():
    """With the next frame's depth, pixels hidden there turn invalid: their brightness disagrees
    with where the flow sends them, while the valid pixels' agrees."""
    cfg = SynthConfig(sequences=["00"], frames=40, height=128, width=384, motion="car-jitter", photometric=False)
    seq = SequenceRenderer(cfg, 0, 40, Path("unused"))
    photo_valid, photo_occluded, checked = [], [], 0
    for k in range(0, 36, 5):
        rgb, hits = seq.renderer.render(seq.path.poses[k])
        rgb2, hits2 = seq.renderer.render(seq.path.poses[k + 1])
        flow_view, in_view = flow_to_next(seq.camera, hits, seq.path.poses[k + 1])
        flow, valid = flow_to_next(seq.camera, hits, seq.path.poses[k + 1], hits2.depth)
        H, W = valid.shape
        v, u = np.mgrid[0:H, 0:W]
        tx, ty = u + flow_view[..., 0], v + flow_view[..., 1]
        assert ((tx >= 0) & (tx <= W - 1) & (ty >= 0) & (ty <= H - 1))[in_view].all()
        assert not (valid & ~in_view).any()
        occluded = in_view & ~valid
        warped = cv2.remap(rgb2.astype(np.float32), tx.astype(np.float32), ty.astype(np.float32), cv2.INTER_LINEAR)
        err = np.abs(warped - rgb.astype(np.float32)).mean(-1)
        photo_valid.append(err[valid])
        photo_occluded.append(err[occluded])
        checked += occluded.sum()
    assert checked > 500
    assert np.mean(np.concatenate(photo_occluded)) > 3 * np.mean(np.concatenate(photo_valid))


@pytest.fixture(scope="module")
def flow_data(tmp_path_factory):
    root = tmp_path_factory.mktemp("flow") / "root"
    generate_dataset(root, SynthConfig(sequences=["00", "01"], frames=[12, 8], height=128, width=384, motion="car-jitter", flow=True, seed=11), progress=False)
    return root


def test_flow_pngs_round_trip_and_downsample_to_the_network_size(flow_data, tmp_path):
    flow, valid = read_kitti_flow(flow_data / "sequences" / "00" / "flow" / "000003.png")
    assert flow.shape == (128, 384, 2) and 0.3 < valid.mean() < 1.0 and np.abs(flow[valid]).max() > 1
    small, small_valid = downsample_flow(flow, valid, 2)
    block = flow[:2, :2].reshape(-1, 2)
    if valid[:2, :2].all():
        np.testing.assert_allclose(small[0, 0], block.mean(0) / 2, rtol=1e-6)
    assert small_valid[0, 0] == valid[:2, :2].all()
    pairs = load_flow_pairs(flow_data, ["00", "01"], 64, 192, tmp_path / "cache", progress=False)
    assert len(pairs) == 11 + 7 and pairs.images.shape == (18, 2, 64, 192, 3)
    again = load_flow_pairs(flow_data, ["00", "01"], 64, 192, tmp_path / "cache", progress=False)
    assert isinstance(again.flow, np.memmap) and np.array_equal(again.flow, pairs.flow)
    with pytest.raises(ValueError, match="integer multiple"):
        load_flow_pairs(flow_data, ["00"], 48, 192, None, progress=False)


def test_flow_pairs_are_written_to_and_read_from_their_cache_and_sets_are_not_concatenated(flow_data, tmp_path):
    """Built straight into memory-mapped cache files (the first call as well as the second), no
    partial folder left; two sets read as one without copying (benchmarks/bench_flow_memory.py
    measures the memory), pair for pair equal to the in-memory arrays."""
    from clvo.training.flow_pairs import FlowPairs, concat_pairs

    a = load_flow_pairs(flow_data, ["00"], 64, 192, tmp_path / "cache", progress=False)
    b = load_flow_pairs(flow_data, ["01"], 64, 192, tmp_path / "cache", progress=False)
    assert isinstance(a.images, np.memmap) and isinstance(b.flow, np.memmap)
    assert not list((tmp_path / "cache").glob("*.partial*"))
    ref = load_flow_pairs(flow_data, ["00", "01"], 64, 192, None, progress=False)
    both = concat_pairs([a, b])
    assert len(both) == len(ref) == 18 and both.index == ref.index
    for i in (0, 10, 11, 17, -1):
        np.testing.assert_array_equal(both.images[i], ref.images[i])
        np.testing.assert_array_equal(both.valid[i], ref.valid[i])
    idx = np.array([3, 12, 0])
    np.testing.assert_array_equal(both.flow[idx], ref.flow[idx])
    for x, y in zip(FlowPairs(both)[12], FlowPairs(ref)[12]):
        assert torch.equal(x, y)
    with pytest.raises(IndexError):
        both.images[18]
    bad = tmp_path / "bad.png"
    cv2.imwrite(str(bad), np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(ValueError, match="bad.png: not a KITTI flow PNG"):
        read_kitti_flow(bad)


def test_augmentation_keeps_the_flow_exact():
    """After a flip and a shift of the second image, img1(x) still equals img2'(x + flow')
    wherever the augmented ground truth is valid (photometric changes off)."""
    rng = np.random.default_rng(0)
    H, W = 32, 48
    img2 = rng.uniform(0, 255, (H, W, 3)).astype(np.float32)
    d = np.array([3, -2])  # img1(x) = img2(x + d): a pure translation
    ys, xs = np.clip(np.arange(H) + d[1], 0, H - 1), np.clip(np.arange(W) + d[0], 0, W - 1)
    img1 = img2[ys][:, xs]
    flow = np.broadcast_to(d.astype(np.float32), (H, W, 2)).copy()
    v, u = np.mgrid[0:H, 0:W]
    valid = (u + d[0] <= W - 1) & (v + d[1] >= 0)
    a = FlowAugment(flip=1.0, shift=4, brightness=0, contrast=0, gamma=0, colour=0, pair_difference=0, noise=0)
    im, fl, va = augment_pair(np.stack([img1, img2]), flow, valid, a, np.random.default_rng(3))
    tx, ty = (u + fl[..., 0]).astype(int), (v + fl[..., 1]).astype(int)
    assert va.sum() > 0.5 * H * W and np.allclose(fl[va], fl[va][0])
    np.testing.assert_allclose(im[1][ty[va], tx[va]], im[0][va], atol=1e-3)


def test_multiscale_loss_weights_masks_and_scales():
    B, H, W = 2, 64, 128
    flow = torch.randn(B, 2, H, W) * 5
    valid = torch.rand(B, H, W) > 0.3
    def pooled(f, k):
        v = valid.unsqueeze(1).float()
        return torch.nn.functional.avg_pool2d(f * v, k) / torch.nn.functional.avg_pool2d(v, k).clamp_min(1e-12)
    exact = [pooled(flow / 20, 4 * 2**i) for i in range(5)]
    assert multiscale_epe_loss(exact, flow, valid).item() == pytest.approx(0.0, abs=1e-6)
    garbage = flow.clone()
    garbage[~valid.unsqueeze(1).expand_as(flow)] = 1e4  # invalid pixels never reach the loss
    assert multiscale_epe_loss(exact, garbage, valid).item() == pytest.approx(0.0, abs=1e-6)
    off = [e.clone() for e in exact]
    off[2][:, 0] += 0.5  # flow4 off by 0.5 (flow / 20 units) in u everywhere
    mask4 = torch.nn.functional.avg_pool2d(valid.unsqueeze(1).float(), 16) > 0
    assert mask4.all()
    assert multiscale_epe_loss(off, flow, valid).item() == pytest.approx(SCALE_WEIGHTS[2] * 0.5, rel=1e-5)
    assert SCALE_WEIGHTS == (0.32, 0.16, 0.08, 0.04, 0.02)


def test_flow_metrics_follow_the_kitti_definitions():
    gt = np.zeros((1, 4, 2))
    gt[0, :, 0] = [10, 10, 100, 100]
    est = gt.copy()
    est[0, :, 0] += [2, 4, 4, 6]  # outliers: > 3 px and > 5 % of |gt|: the 2nd (4 > 0.5) and 4th (6 > 5); not 3rd (4 < 5)
    m = flow_errors(est, gt, np.ones((1, 4), bool))
    assert m["epe"] == pytest.approx(4.0) and m["fl_all_pct"] == pytest.approx(50.0)
    m = flow_errors(est, gt, np.array([[True, False, False, False]]))
    assert m["pixels"] == 1 and m["epe"] == pytest.approx(2.0) and m["fl_all_pct"] == 0
    rgb = flow_to_color(np.array([[[1.0, 0.0], [0.0, 0.0]]]))
    assert tuple(rgb[0, 1]) == (255, 255, 255) and rgb[0, 0].min() == 0  # zero flow is white, the longest saturated


def test_checkpoints_of_any_width_in_nvidias_layout(tmp_path):
    torch.manual_seed(0)
    net = FlowNet2CSS(width=0.25, max_displacement=8, stride2=2).eval()
    x = torch.rand(1, 3, 2, 64, 128) * 255
    path = save_flownet2(net, tmp_path / "FlowNet2-CSS_checkpoint.pth.tar", epoch=3, best_epe=1.5)
    obj = torch.load(path, weights_only=True)
    assert obj["arch"] == "FlowNet2CSS" and obj["epoch"] == 3 and list(obj["state_dict"]) == list(net.state_dict())
    keys = json.loads((ROOT.parent / "shared" / "reference" / "flownet2" / "flownet2_state_dict_keys.json").read_text())["FlowNet2CSS"]["keys"] \
        if (ROOT.parent / "shared" / "reference" / "flownet2").is_dir() else None
    if keys is not None:
        assert [k for k, _ in keys] == list(obj["state_dict"])  # NVIDIA's names, in NVIDIA's order
    loaded = load_flownet2(path)
    with torch.no_grad():
        assert torch.equal(loaded(x), net(x))
    half = load_flownet2(save_flownet2(net, tmp_path / "half.pth.tar", half=True))
    assert next(half.parameters()).dtype == torch.float32
    bare = {"state_dict": {k: v for k, v in net.state_dict().items()}}  # no clvo entry: widths read off the shapes
    with torch.no_grad():
        ref = net(x)
        assert (half(x) - ref).abs().mean() < 0.02 * ref.abs().mean()  # float16 weights: rounding only
        assert torch.equal(load_flownet2(bare)(x), ref)


@pytest.mark.slow(15)
def test_pretraining_on_two_ddp_processes_writes_one_whole_checkpoint(flow_data, tmp_path):
    """``clvo pretrain-flow devices=2`` (DDP, Lightning starting the second process), where every
    rank saves each stage's file: the run ends, says so once, and its checkpoint loads."""
    import os
    import subprocess
    import sys

    out = tmp_path / "run"
    ov = [f"sets=[{{root: {flow_data}, train: ['00'], val: ['01']}}]", "size=tiny", "stages.0.steps=4", "stages.1.steps=3", "stages.2.steps=2",
          "val_every=2", "val_pairs=4", "batch_size=2", f"out={out}", f"cache_dir={tmp_path / 'cache'}", "progress=false", "accelerator=cpu",
          "devices=2"]
    env = {k: v for k, v in os.environ.items() if k not in ("RANK", "LOCAL_RANK", "NODE_RANK", "WORLD_SIZE", "SLURM_PROCID")}
    p = subprocess.run([sys.executable, "-m", "clvo.cli.main", "pretrain-flow", "--config", str(ROOT / "configs" / "flownet2_tiny_synth.yaml"), *ov],
                       cwd=ROOT, env=dict(env, OMP_NUM_THREADS="1"), capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert p.stdout.count("FlowNet2-CSS written to") == 1, p.stdout
    net = load_flownet2(out / "FlowNet2-CSS_checkpoint.pth.tar")
    assert all(torch.isfinite(v).all() for v in net.state_dict().values())
    assert not list(out.rglob("*.tmp"))


@pytest.fixture(scope="module")
def pretrained(flow_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("pretrain") / "run"
    ov = [f"sets=[{{root: {flow_data}, train: ['00'], val: ['01']}}]", "size=tiny", "stages.0.steps=4", "stages.1.steps=3", "stages.2.steps=2",
          "val_every=2", "val_pairs=4", "batch_size=2", f"out={out}", f"cache_dir={out.parent / 'cache'}", "progress=false", "accelerator=cpu", "devices=1"]
    assert main(["pretrain-flow", "--config", str(ROOT / "configs" / "flownet2_tiny_synth.yaml"), *ov]) == 0
    return out, ov


def test_pretrain_flow_trains_each_stage_with_the_ones_before_it_frozen(pretrained):
    out, ov = pretrained
    c, cs, css = (load_flownet2(out / s / "FlowNet2-CSS_checkpoint.pth.tar") for s in ("C", "CS", "CSS"))
    def part(m, name):
        return {k: v for k, v in m.state_dict().items() if k.startswith(name)}
    def same(a, b):
        return all(torch.equal(a[k], b[k]) for k in a)
    assert same(part(c, "flownetc"), part(cs, "flownetc")) and same(part(cs, "flownetc"), part(css, "flownetc"))
    assert same(part(cs, "flownets_1"), part(css, "flownets_1"))
    assert not same(part(c, "flownets_1"), part(cs, "flownets_1")) and not same(part(cs, "flownets_2"), part(css, "flownets_2"))
    final = torch.load(out / "FlowNet2-CSS_checkpoint.pth.tar", weights_only=True)
    assert final["state_dict"]["flownetc.conv1.0.weight"].dtype == torch.float16  # the config asks for half precision
    assert final["clvo"]["input_size"] == [64, 192] and (out / "config.yaml").exists()
    assert (out / "C" / "csv" / "metrics.csv").read_text().count("\n") > 2
    # Repeating the command trains nothing again: every stage is done.
    before = {p: p.stat().st_mtime_ns for p in out.glob("*/FlowNet2-CSS_checkpoint.pth.tar")}
    assert main(["pretrain-flow", "--config", str(ROOT / "configs" / "flownet2_tiny_synth.yaml"), *ov]) == 0
    assert before == {p: p.stat().st_mtime_ns for p in out.glob("*/FlowNet2-CSS_checkpoint.pth.tar")}


def test_flow_eval_writes_one_table_of_stages_and_classical_flow(pretrained, flow_data, tmp_path, capsys):
    out, _ = pretrained
    ev = tmp_path / "ev"
    assert main(["flow-eval", "--checkpoint", str(out / "FlowNet2-CSS_checkpoint.pth.tar"), "--data", str(flow_data), "--sequences", "01",
                 "--out", str(ev), "--images", "2"]) == 0
    m = json.loads((ev / "flow_metrics.json").read_text())
    assert list(m["methods"]) == ["zero flow", "FlowNet2-C", "FlowNet2-CS", "FlowNet2-CSS", "DIS (medium)", "Farneback"]
    pairs = load_flow_pairs(flow_data, ["01"], 64, 192, None, progress=False)
    mag = np.linalg.norm(pairs.flow, axis=-1)[pairs.valid]
    assert m["methods"]["zero flow"]["epe"] == pytest.approx(mag.mean(), rel=1e-6) and m["pairs"] == 7
    assert m["methods"]["DIS (medium)"]["epe"] < 0.5 * m["methods"]["zero flow"]["epe"]
    assert len(list(ev.glob("flow_01_*.png"))) == 2 and "FlowNet2-CSS" in capsys.readouterr().out


def test_clvo_cascade_starts_from_a_tiny_prior(pretrained):
    from clvo.models import build_model, copy_flownet2css_into_clvo, model_config

    out, _ = pretrained
    model = build_model(model_config("clvo", "tiny"))
    keys = copy_flownet2css_into_clvo(model, out / "FlowNet2-CSS_checkpoint.pth.tar")
    prior = load_flownet2(out / "FlowNet2-CSS_checkpoint.pth.tar").state_dict()
    assert len(keys) > 100 and all(torch.equal(model.state_dict()[k], prior[k]) for k in keys)
    assert not any(k.startswith("flownets_2.predict") or k.startswith("flownets_2.deconv") for k in keys)  # S2 without refinement


def test_pretrain_flow_network_s_trains_a_flownet2_s_for_deepvo(flow_data, tmp_path, capsys):
    """network=s: one stage, S, trains a FlowNet2-S on the stacked pair; its file loads as NVIDIA's
    FlowNet2-S, the multi-scale loss falls, flow-eval reads it, and DeepVO's encoder copies from it."""
    from clvo.models import FlowNet2S, build_model, copy_flownets_into_deepvo, model_config

    out = tmp_path / "s"
    ov = [f"sets=[{{root: {flow_data}, train: ['00'], val: ['01']}}]", "stages.0.steps=40", "stages.0.lr=1e-3", "val_every=20", "val_pairs=4",
          "batch_size=2", f"out={out}", f"cache_dir={tmp_path / 'cache'}", "progress=false", "accelerator=cpu", "devices=1"]
    assert main(["pretrain-flow", "--config", str(ROOT / "configs" / "flownets_tiny_synth.yaml"), *ov]) == 0
    assert "FlowNet2-S written to" in capsys.readouterr().out
    net = load_flownet2(out / "FlowNet2-S_checkpoint.pth.tar")
    assert type(net) is FlowNet2S and not (out / "FlowNet2-CSS_checkpoint.pth.tar").exists()
    import csv

    rows = [r for r in csv.DictReader((out / "S" / "csv" / "metrics.csv").open()) if r.get("val/epe")]
    assert len(rows) == 2 and all(np.isfinite(float(r["val/epe"])) for r in rows)  # validated every val_every steps
    losses = [float(r["train/loss_step"]) for r in csv.DictReader((out / "S" / "csv" / "metrics.csv").open()) if r.get("train/loss_step")]
    assert np.mean(losses[-2:]) < np.mean(losses[:2]), losses
    ev = tmp_path / "ev"
    assert main(["flow-eval", "--checkpoint", str(out / "FlowNet2-S_checkpoint.pth.tar"), "--data", str(flow_data), "--sequences", "01",
                 "--out", str(ev), "--images", "0"]) == 0
    assert "FlowNet2-S" in json.loads((ev / "flow_metrics.json").read_text())["methods"]
    deepvo = build_model(model_config("deepvo", "tiny"))
    keys = copy_flownets_into_deepvo(deepvo, out / "FlowNet2-S_checkpoint.pth.tar")
    assert len(keys) == 18 and all(torch.equal(deepvo.state_dict()[k], net.state_dict()[k.removeprefix("encoder.")]) for k in keys)
    from clvo.training.flow_config import load_flow_config

    with pytest.raises(ValueError, match="network s trains one stage, S"):
        load_flow_config(str(ROOT / "configs" / "flownets_tiny_synth.yaml"), ["stages.0.name=C"])


PRIOR = ROOT / "weights" / "flownet2css_tiny_synth.pth.tar"


@pytest.mark.slow(18)
@pytest.mark.parametrize("motion, size", [("car", (64, 192)), ("walk", (64, 128))])
def test_committed_prior_beats_farneback_on_pairs_it_never_saw(tmp_path, motion, size):
    """The committed tiny FlowNet2-CSS (weights/flownet2css_tiny_synth.md) on pairs rendered with
    a seed no training used, car at the tiny model's 64x192 and walk at 64x128: each stage
    improves on the one before, and the cascade's EPE is below half of zero flow's and below
    OpenCV Farneback's, both measured here on the same pairs. These 199 car pairs: zero 3.16,
    C 0.74, CS 0.48, CSS 0.47, Farneback 0.92, DIS 0.77 px. On walk pairs the margin is thin: on
    these 149 the cascade is 7 % above Farneback (zero 2.48, C 0.78, CS 0.60, CSS 0.58, Farneback
    0.55), on 1,194 others 9-17 % below it (the .md's table), so the walk bound allows 15 %."""
    root = tmp_path / motion
    h, w = size
    generate_dataset(root, SynthConfig(sequences=["00"], frames=200 if motion == "car" else 150, height=2 * h, width=2 * w, motion=motion,
                                       flow=True, seed=4321), progress=False)
    pairs = load_flow_pairs(root, ["00"], h, w, None, progress=False)
    from clvo.training.flow_eval import evaluate_flow

    results, _, _ = evaluate_flow(load_flownet2(PRIOR), pairs)
    epe = {k: v["epe"] for k, v in results.items()}
    assert epe["FlowNet2-C"] > epe["FlowNet2-CS"] > epe["FlowNet2-CSS"], epe
    assert epe["FlowNet2-CSS"] < 0.5 * epe["zero flow"], epe
    assert epe["FlowNet2-CSS"] < (1.0 if motion == "car" else 1.15) * epe["Farneback"], epe
    assert PRIOR.stat().st_size <= 16 * 2**20


def test_pretrain_flow_can_start_from_a_prior_of_its_size(pretrained, tmp_path, capsys):
    """init= fine-tunes a prior: the first stage starts from its weights (the stages after C keep
    them until trained), and a prior of another size is refused by name."""
    out, ov = pretrained
    prior = out / "FlowNet2-CSS_checkpoint.pth.tar"
    run = [o for o in ov if not o.startswith("out=")] + [f"out={tmp_path / 'ft'}", f"init={prior}", "stages.0.steps=1", "stages.1.steps=1",
                                                          "stages.2.steps=1"]
    assert main(["pretrain-flow", "--config", str(ROOT / "configs" / "flownet2_tiny_synth.yaml"), *run]) == 0
    start, c = load_flownet2(prior), load_flownet2(tmp_path / "ft" / "C" / "FlowNet2-CSS_checkpoint.pth.tar")
    w0, w1 = start.state_dict(), c.state_dict()
    assert all(torch.equal(w0[k].float(), w1[k]) for k in w0 if k.startswith("flownets_2"))  # untouched by stage C
    assert not all(torch.equal(w0[k].float(), w1[k]) for k in w0 if k.startswith("flownetc"))
    small = [o for o in run if not o.startswith(("out=", "size="))] + [f"out={tmp_path / 'full'}", "size=full"]
    assert main(["pretrain-flow", "--config", str(ROOT / "configs" / "flownet2_tiny_synth.yaml"), *small]) == 2
    assert "not a FlowNet2-CSS of size=full" in capsys.readouterr().err
