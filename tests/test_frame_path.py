"""One frame path: what a model is trained on and what ``clvo infer`` feeds it are the same tensors,
byte for byte, for the same recording: a shared real KITTI clip (grey, 1226x370, resized to the
model's input), a rendered one (colour), and images stored with 16 bits a channel, which the
training cache's own decoder used to round differently (x >> 8 against x / 257) from every other
reader of frames."""

from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from clvo.cli.infer import frames_from
from clvo.cli.main import build_parser
from clvo.recordings.frames import FrameSpec
from clvo.synth import SynthConfig, generate_dataset
from clvo.training.data import load_sequences
from clvo.training.subtrajectories import Normalizer

from .conftest import shared

H, W = 64, 192


def trained_and_inferred(root: Path, name: str, cache: Path, spec: FrameSpec = FrameSpec(H, W)) -> tuple[np.ndarray, np.ndarray]:
    train = load_sequences(str(root), [name], spec, "auto", str(cache), progress=False)[0].frames
    args = build_parser().parse_args(["infer", "--checkpoint", "unused", "--from", "kitti", str(root / "sequences" / name), "--out", "unused"])
    infer = np.stack([f for _, f in frames_from(args, spec)])
    return np.asarray(train), infer


def assert_same_tensors(train: np.ndarray, infer: np.ndarray) -> None:
    assert train.shape == infer.shape == (len(train), H, W, 3)
    assert np.array_equal(train, infer)
    norm = Normalizer(np.array([0.4, 0.41, 0.42], np.float32), np.array([0.2, 0.21, 0.22], np.float32))
    assert torch.equal(norm(train[:4]), norm(infer[:4]))


def test_real_kitti_clip_reaches_training_and_infer_as_the_same_tensors(tmp_path):
    root = shared("kitti_mini")
    train, infer = trained_and_inferred(root, "06", tmp_path / "cache")
    assert_same_tensors(train, infer)
    assert np.array_equal(train[..., 0], train[..., 2])  # grey image_0, three equal channels


def test_rendered_clip_reaches_training_and_infer_as_the_same_tensors(tmp_path):
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=6, height=128, width=384, seed=2), progress=False)
    train, infer = trained_and_inferred(tmp_path / "r", "00", tmp_path / "cache")
    assert_same_tensors(train, infer)
    assert not np.array_equal(train[..., 0], train[..., 2])  # colour, and RGB in both (a BGR/RGB mix-up shows here)


def test_sixteen_bit_images_decode_alike_in_training_and_infer(tmp_path):
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=4, height=128, width=384, seed=3), progress=False)
    folder = tmp_path / "r" / "sequences" / "00" / "image_2"
    for p in sorted(folder.glob("*.png")):
        img = cv2.imread(str(p), cv2.IMREAD_COLOR).astype(np.uint16)
        cv2.imwrite(str(p), img * 257 + (np.arange(img.size).reshape(img.shape) % 200).astype(np.uint16))  # low bytes that round apart
    assert cv2.imread(str(next(folder.glob("*.png"))), cv2.IMREAD_UNCHANGED).dtype == np.uint16
    train, infer = trained_and_inferred(tmp_path / "r", "00", tmp_path / "cache")
    assert_same_tensors(train, infer)


def test_a_grey_model_sees_grey_frames_in_training_and_in_infer(tmp_path):
    """``data.grey=true`` reaches the checkpoint's config, and from it the frames infer makes: the
    same grey tensors (three equal channels) that training cached from a colour clip."""
    import dataclasses

    from omegaconf import OmegaConf

    from clvo.training.checkpoint import load_trained
    from clvo.training.config import load_config

    from .helpers import tiny_checkpoint

    assert FrameSpec.of(OmegaConf.to_container(OmegaConf.structured(load_config(None, ["data.grey=true"])))).grey
    assert not FrameSpec.of(OmegaConf.to_container(OmegaConf.structured(load_config(None, [])))).grey
    assert not FrameSpec.of({"model": {"height": H, "width": W}, "data": {}}).grey  # a checkpoint from before data.grey
    _, _, cfg = load_trained(tiny_checkpoint(tmp_path / "g.ckpt", cache_dir=tmp_path / "cache", grey=True))
    spec = FrameSpec.of(cfg)
    assert spec.grey and dataclasses.replace(spec, grey=False) == FrameSpec(H, W)
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=6, height=128, width=384, seed=2), progress=False)
    train, infer = trained_and_inferred(tmp_path / "r", "00", tmp_path / "cache", spec)
    assert_same_tensors(train, infer)
    assert np.array_equal(train[..., 0], train[..., 1]) and np.array_equal(train[..., 0], train[..., 2])
    colour, _ = trained_and_inferred(tmp_path / "r", "00", tmp_path / "cache")
    assert not np.array_equal(colour[..., 0], colour[..., 2])  # the colour cache is another file, not the grey one reused


@pytest.fixture(autouse=True)
def _cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing here may write into the clone
