"""The paper's path at the paper's size, on a CPU: a KITTI-layout tree built here with KITTI's
three frame sizes (1241x376 for 00-02, 1242x375 for 03, 1226x370 for 04-10), NVIDIA's
FlowNet2-CSS checkpoint written as flownet2-pytorch wrote it (the old torch format, storages on
``cuda:0``, ``best_EPE`` a tensor), and ``clvo reproduce --plan configs/reproduce/kitti.yaml``
running its first CL-VO row (full size, the cascade fine-tuned from that file, ``deterministic:
warn``) for two training steps and predicting its test sequences. One curriculum stage, not
GA-CL's three: each epoch writes a last.ckpt of 2.8 GB (weights and Adam's moments) and a
weights-only best.ckpt of 0.95 GB, and the stage switching is tested at the tiny size
(test_training, test_curriculum)."""

import collections
import io
import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
import yaml

from clvo.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
SIZES = {**dict.fromkeys(["00", "01", "02"], (376, 1241, 718.856)), "03": (375, 1242, 721.5377),
         **dict.fromkeys(["04", "05", "06", "07", "08", "09", "10"], (370, 1226, 707.0912))}


def kitti_tree(root: Path, frames: dict[str, int], seed: int = 0) -> None:
    """Grey frames of a textured plane sliding by 6 px a frame, 1 m forward a frame, KITTI's files."""
    rng = np.random.default_rng(seed)
    texture = cv2.GaussianBlur(rng.integers(0, 256, (400, 1600), dtype=np.uint8), (0, 0), 2.0)
    (root / "poses").mkdir(parents=True)
    for name, n in frames.items():
        h, w, f = SIZES[name]
        seq = root / "sequences" / name
        (seq / "image_0").mkdir(parents=True)
        for i in range(n):
            cv2.imwrite(str(seq / "image_0" / f"{i:06d}.png"), texture[:h, 6 * i : 6 * i + w])
        P = f"{f} 0 {w / 2} 0 0 {f} {h / 2} 0 0 0 1 0"
        (seq / "calib.txt").write_text("".join(f"P{k}: {P}\n" for k in range(4)) + "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n")
        (seq / "times.txt").write_text("".join(f"{0.1 * i:e}\n" for i in range(n)))
        poses = [f"1 0 0 0 0 1 0 0 0 0 1 {float(i)}" for i in range(n)]
        (root / "poses" / f"{name}.txt").write_text("\n".join(poses) + "\n")


def nvidia_css_checkpoint(path: Path) -> None:
    """FlowNet2-CSS weights in NVIDIA's file layout and old torch format (see test_models)."""
    from clvo.models import FlowNet2CSS

    torch.manual_seed(0)
    state = collections.OrderedDict(FlowNet2CSS().state_dict())
    buf = io.BytesIO()
    torch.save({"arch": "FlowNet2CSS", "epoch": 150, "state_dict": state, "best_EPE": torch.tensor(1.9)}, buf,
               _use_new_zipfile_serialization=False, pickle_protocol=2)
    path.write_bytes(buf.getvalue().replace(b"X\x03\x00\x00\x00cpu", b"X\x06\x00\x00\x00cuda:0"))


@pytest.mark.slow(200)
def test_kitti_plan_runs_full_size_clvo_on_kittis_frame_sizes(tmp_path):
    data, out = tmp_path / "kitti", tmp_path / "out"
    kitti_tree(data, {**dict.fromkeys(["00", "01", "02", "08", "09"], 10), **dict.fromkeys(["03", "04", "05", "06", "07", "10"], 2)})
    nvidia_css_checkpoint(tmp_path / "FlowNet2-CSS_checkpoint.pth.tar")
    plan = yaml.safe_load((ROOT / "configs" / "reproduce" / "kitti.yaml").read_text())
    first = plan["methods"][0]
    assert first["name"] == "CL-VO (GA-CL)" and first["config"] == "configs/clvo_kitti.yaml"
    for m in plan["methods"]:
        if "config" in m:
            m["config"] = str(ROOT / m["config"])
    plan["budget"] = {"epochs": 1, "overrides": [
        "data.per_sequence=1", "data.batch_size=1", "data.min_len=2", "data.max_len=2", "data.val_len=1", "max_batches_per_epoch=2",
        "curriculum.alphas=[1.0]",
        f"data.cache_dir={tmp_path / 'cache'}", f"flownet2_css={tmp_path / 'FlowNet2-CSS_checkpoint.pth.tar'}", "accelerator=cpu", "devices=1"]}
    (tmp_path / "kitti.yaml").write_text(yaml.safe_dump(plan, sort_keys=False))
    assert main(["reproduce", "--plan", str(tmp_path / "kitti.yaml"), "--data", str(data), "--out", str(out), "--only", "CL-VO (GA-CL)/seed0",
                 "--no-progress"]) == 0
    run = out / "runs" / "cl-vo_ga-cl" / "seed0"
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    assert cfg["model"]["size"] == "full" and (cfg["model"]["height"], cfg["model"]["width"]) == (192, 640)
    assert cfg["model"]["freeze_flow"] is False and cfg["deterministic"] == "warn" and cfg["precision"] == "32-true"
    ck = torch.load(run / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False, mmap=True)
    assert ck["global_step"] == 2
    assert len(ck["optimizer_states"][0]["state"]) == len(ck["state_dict"])  # Adam holds every weight: the cascade is trained too
    css = torch.load(tmp_path / "FlowNet2-CSS_checkpoint.pth.tar", map_location="cpu", weights_only=True)["state_dict"]
    moved = (ck["state_dict"]["model.flownetc.conv1.0.weight"] - css["flownetc.conv1.0.weight"]).abs().max()
    assert 0 < moved < 0.1  # started from the NVIDIA file, then fine-tuned by the two steps
    for name in ["03", "04", "05", "06", "07", "10"]:
        est = np.loadtxt(run / "test" / f"{name}.txt")
        assert est.shape == (2, 12) and np.isfinite(est).all()
    frames = json.loads((run / "frames.json").read_text())
    assert {n: tuple(v["source"]) for n, v in frames.items()} == {"00": (376, 1241), "01": (376, 1241), "02": (376, 1241),
                                                                   "08": (370, 1226), "09": (370, 1226)}
    assert frames["00"]["focal_px_at_input"][0] == pytest.approx(718.856 * 640 / 1241)
    best = torch.load(run / "checkpoints" / "best.ckpt", map_location="cpu", weights_only=False, mmap=True)
    assert "optimizer_states" not in best and (run / "checkpoints" / "best.ckpt").stat().st_size < 0.4 * (run / "checkpoints" / "last.ckpt").stat().st_size
    shutil.rmtree(out)  # 3.8 GB of checkpoints
