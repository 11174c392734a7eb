"""``clvo infer`` and ``clvo eval`` on a checkpoint: streaming equals whole-sequence inference,
and both file formats come out right."""

import json

import cv2
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from clvo.cli.main import main
from clvo.evaluation.result import Result
from clvo.io import read_kitti_poses, read_tum
from clvo.models import build_model, model_config
from clvo.synth import SynthConfig, generate_dataset
from clvo.training.config import TrainConfig


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A checkpoint laid out as ``clvo train`` writes it, around an untrained tiny DeepVO."""
    d = tmp_path_factory.mktemp("ckpt")
    torch.manual_seed(0)
    cfg = TrainConfig()
    cfg.model = model_config("deepvo", "tiny")
    model = build_model(cfg.model)
    ckpt = {
        "state_dict": {f"model.{k}": v for k, v in model.state_dict().items()},
        "clvo": {"config": OmegaConf.to_container(OmegaConf.structured(cfg)), "normalizer": {"mean": [0.4, 0.4, 0.4], "std": None}, "curriculum": {}},
    }
    torch.save(ckpt, d / "m.ckpt")
    generate_dataset(d / "root", SynthConfig(sequences=["00"], frames=12, height=64, width=192, seed=2), progress=False)
    return d


def test_infer_on_images_equals_eval(checkpoint, tmp_path):
    d = checkpoint
    images = d / "root" / "sequences" / "00" / "image_2"
    assert main(["infer", "--checkpoint", str(d / "m.ckpt"), "--images", str(images), "--out", str(tmp_path / "s.txt")]) == 0
    assert main(["eval", "--checkpoint", str(d / "m.ckpt"), "--data", str(d / "root"), "--sequences", "00", "--out", str(tmp_path / "e"),
                 "--cache-dir", str(tmp_path / "cache"), "--no-plots"]) == 0
    streamed = read_kitti_poses(tmp_path / "s.txt").poses
    chunked = read_kitti_poses(tmp_path / "e" / "00.txt").poses
    assert len(streamed) == 12
    np.testing.assert_allclose(streamed, chunked, atol=1e-5)
    saved = Result.load(tmp_path / "e" / "result.zip")  # for clvo compare
    assert saved.metrics == json.loads((tmp_path / "e" / "metrics.json").read_text()) and saved.label == str(d / "m.ckpt")
    assert np.array_equal(saved.arrays["00"]["est"], chunked)


def test_infer_on_a_video_writes_tum(checkpoint, tmp_path):
    d = checkpoint
    frames = sorted((d / "root" / "sequences" / "00" / "image_2").glob("*.png"))
    writer = cv2.VideoWriter(str(tmp_path / "v.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (192, 64))
    for f in frames:
        writer.write(cv2.imread(str(f)))
    writer.release()
    assert main(["infer", "--checkpoint", str(d / "m.ckpt"), "--video", str(tmp_path / "v.avi"), "--out", str(tmp_path / "v.txt"), "--format", "tum"]) == 0
    traj = read_tum(tmp_path / "v.txt")
    assert len(traj) == len(frames)
    np.testing.assert_allclose(np.diff(traj.stamps), 0.1, atol=1e-6)
    np.testing.assert_allclose(traj.poses[0], np.eye(4), atol=1e-12)


def test_infer_errors_are_clear(checkpoint, tmp_path, capsys):
    assert main(["infer", "--checkpoint", str(tmp_path / "none.ckpt"), "--images", str(tmp_path), "--out", str(tmp_path / "x.txt")]) == 2
    assert "no such checkpoint" in capsys.readouterr().err
    assert main(["infer", "--checkpoint", str(checkpoint / "m.ckpt"), "--images", str(tmp_path), "--out", str(tmp_path / "x.txt")]) == 2
    assert "holds no .png or .jpg images" in capsys.readouterr().err


def test_infer_from_a_tum_folder_writes_its_time_stamps(checkpoint, tmp_path):
    """``--from tum``: the frames of rgb.txt, stamped with its times (ground truth not needed)."""
    d = checkpoint
    folder = tmp_path / "rgbd_dataset_freiburg3_walk"
    (folder / "rgb").mkdir(parents=True)
    frames = sorted((d / "root" / "sequences" / "00" / "image_2").glob("*.png"))
    stamps = 1305031102.0 + np.cumsum(np.full(len(frames), 1 / 30))
    lines = []
    for t, f in zip(stamps, frames):
        (folder / "rgb" / f"{t:.6f}.png").write_bytes(f.read_bytes())
        lines.append(f"{t:.6f} rgb/{t:.6f}.png")
    (folder / "rgb.txt").write_text("# timestamp filename\n" + "\n".join(lines) + "\n")
    assert main(["infer", "--checkpoint", str(d / "m.ckpt"), "--from", "tum", str(folder), "--out", str(tmp_path / "t.txt"), "--out-format", "tum"]) == 0
    traj = read_tum(tmp_path / "t.txt")
    np.testing.assert_allclose(traj.stamps, np.round(stamps, 6), atol=1e-6)
    assert main(["infer", "--checkpoint", str(d / "m.ckpt"), "--images", str(d / "root" / "sequences" / "00" / "image_2"), "--out",
                 str(tmp_path / "i.txt"), "--out-format", "tum"]) == 0
    np.testing.assert_allclose(traj.poses, read_tum(tmp_path / "i.txt").poses, atol=1e-9)  # the same pixels give the same poses


def test_device_option_is_checked(checkpoint, tmp_path, capsys):
    """``--device``: ``auto`` runs where CUDA is, else on the CPU; a device this machine lacks or a
    name torch does not know is a clear error before any frame is read."""
    from clvo.models.device import resolve_device

    assert resolve_device("auto") == torch.device("cuda" if torch.cuda.is_available() else "cpu")
    assert resolve_device("cpu") == torch.device("cpu")
    images = checkpoint / "root" / "sequences" / "00" / "image_2"
    missing = f"cuda:{torch.cuda.device_count()}"
    for device, says in [("gpu", "is not a torch device"), (missing, "no such CUDA device here")]:
        assert main(["infer", "--checkpoint", str(checkpoint / "m.ckpt"), "--images", str(images), "--out", str(tmp_path / "t.txt"),
                     "--device", device]) == 2
        assert says in capsys.readouterr().err
        assert not (tmp_path / "t.txt").exists()
    assert main(["infer", "--checkpoint", str(checkpoint / "m.ckpt"), "--images", str(images), "--out", str(tmp_path / "t.txt"), "--device", "cpu"]) == 0
