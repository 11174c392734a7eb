"""Frames darker or brighter than a model's renders (``data.exposure``): one gain a frame brings
its mean grey to the level the model trained on, through every road frames take (training's
cache, ``clvo infer``). The expected levels follow from the gain's definition (mean x gain), not
from the code under test."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from clvo.cli.infer import frames_from
from clvo.cli.main import build_parser
from clvo.recordings.frames import FrameSpec, exposed, model_input
from clvo.synth import SynthConfig, generate_dataset
from clvo.training.data import load_sequences

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing here may write into the clone


def test_one_gain_brings_a_frame_to_the_level_and_keeps_the_order_of_its_pixels():
    img = np.random.default_rng(0).integers(0, 120, (64, 192, 3), dtype=np.uint8)  # mean grey about 0.23
    out = exposed(img, 0.4)  # a gain of about 1.7: nothing saturates
    assert abs(out.mean() / 255 - 0.4) < 0.002
    order = np.argsort(img.ravel(), kind="stable")
    assert np.all(np.diff(out.ravel()[order].astype(int)) >= 0)  # one gain: a brighter pixel stays brighter
    ratio = out[img > 40].astype(float) / img[img > 40]
    assert ratio.std() < 0.02 and abs(ratio.mean() - 0.4 * 255 / img.mean()) < 0.01  # a gain, not an offset


def test_a_saturating_frame_falls_short_and_a_black_one_stays_black():
    half = np.zeros((64, 192, 3), np.uint8)
    half[:, 96:] = 200  # mean grey 0.39: to 0.9 its bright half would need 459
    out = exposed(half, 0.9)
    assert out[:, 96:].min() == 255 and out[:, :96].max() == 0 and out.mean() / 255 < 0.51
    assert not exposed(np.zeros((8, 8, 3), np.uint8), 0.6).any()
    level = np.full((8, 8, 3), 159, np.uint8)  # already at 0.6236
    assert np.abs(exposed(level, 0.6237).astype(int) - 159).max() <= 1


def test_frame_spec_reads_the_exposure_and_refuses_a_level_outside_0_1():
    cfg = {"model": {"height": 64, "width": 192}, "data": {"exposure": 0.62}}
    assert FrameSpec.of(cfg) == FrameSpec(64, 192, exposure=0.62)
    assert FrameSpec.of({"model": {"height": 64, "width": 192}, "data": {}}).exposure is None  # a checkpoint from before
    for bad in (0.0, 1.0, 62.0):
        with pytest.raises(ValueError, match="data.exposure"):
            FrameSpec(64, 192, exposure=bad)
    dark = np.full((128, 384, 3), 60, np.uint8)
    dark[::2] = 20
    assert model_input(dark, FrameSpec(64, 192)).mean() == pytest.approx(40, abs=0.5)  # none named: as it comes
    assert model_input(dark, FrameSpec(64, 192, exposure=0.5)).mean() / 255 == pytest.approx(0.5, abs=0.002)


def test_training_and_infer_bring_a_dark_recording_alike(tmp_path, capsys):
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=4, height=128, width=384, seed=2), progress=False)
    images = tmp_path / "r" / "sequences" / "00" / "image_2"
    for f in images.glob("*.png"):
        cv2.imwrite(str(f), (cv2.imread(str(f)) * 0.4).astype(np.uint8))  # a darker camera
    spec = FrameSpec(64, 192, exposure=0.6)
    cache = str(tmp_path / "cache")
    train = np.asarray(load_sequences(str(tmp_path / "r"), ["00"], spec, "auto", cache, progress=False)[0].frames)
    as_they_come = np.asarray(load_sequences(str(tmp_path / "r"), ["00"], FrameSpec(64, 192), "auto", cache, progress=False)[0].frames)
    args = build_parser().parse_args(["infer", "--checkpoint", "unused", "--from", "kitti", str(images.parent), "--out", "unused"])
    infer = np.stack([f for _, f in frames_from(args, spec)])
    assert np.array_equal(train, infer)
    note = capsys.readouterr().err
    assert "darker than the 0.60 this model's training frames had" in note and "data.exposure" in note
    level = float(as_they_come[0].mean()) / 255
    assert f"mean grey is {level:.2f}" in note and f"({0.6 / level:.2f} for the first" in note
    np.stack([f for _, f in frames_from(args, FrameSpec(64, 192, exposure=round(level, 2)))])
    assert "mean grey" not in capsys.readouterr().err  # a camera near the level: no note
    assert all(abs(f.mean() / 255 - 0.6) < 0.01 for f in train) and as_they_come.mean() / 255 < 0.35
    assert len(list(Path(cache).glob("*.npy"))) == 2 and len(list(Path(cache).glob("*exp0.6000*.npy"))) == 1  # cached apart


def test_the_shipped_model_reads_a_darker_camera_as_it_reads_the_renders(tmp_path):
    """The shipped model names its training frames' mean grey (its normaliser's mean); with it, the
    same rendered clip seen through gains of 0.3 to 1 (a darker camera: real grey ones sit at 0.34-0.37
    where the renders sit at 0.49-0.75) reads the same length to within 3 %, where as the frames come
    the length moves with the gain by more than 10 % (weights/clvo_tiny_synth.md: on the validation
    replays at a mean grey of 0.25 their paths read 0.54-0.93 as long)."""
    import dataclasses

    from clvo.recordings.frames import model_frames
    from clvo.recordings.readers import read_kitti
    from clvo.training.checkpoint import load_trained
    from clvo.training.predict import predict_relative

    model, norm, cfg = load_trained(ROOT / "weights" / "clvo_tiny_synth.ckpt")
    spec = FrameSpec.of(cfg)
    assert spec.exposure == pytest.approx(float(np.mean(norm.mean)), abs=1e-4)
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=30, height=128, width=384, look="randomized", seed=7),
                     progress=False)
    rec = read_kitti(tmp_path / "r", "00", "auto")
    frames = {s: np.stack([f for _, f in model_frames(rec, sp)]) for s, sp in (("on", spec), ("off", dataclasses.replace(spec, exposure=None)))}
    length = lambda f: float(np.linalg.norm(predict_relative(model, f, norm)[:, :3], axis=1).sum())
    gains = (0.3, 0.5, 1.0)
    darker = [(frames["off"].astype(np.float32) * g + 0.5).astype(np.uint8) for g in gains]  # the same frames, a darker camera
    on = np.array([length(np.stack([exposed(f, spec.exposure) for f in d])) for d in darker])
    off = np.array([length(d) for d in darker])
    assert on.max() / on.min() < 1.03
    assert off.max() / off.min() > 1.1


def test_adapt_and_the_road_scale_say_what_the_exposure_does(tmp_path):
    """``clvo adapt`` and ``clvo infer --camera-height`` read frames through ``load_frames``: its note
    names a dark camera's gain and says nothing for one near the renders' level."""
    from clvo.adaptation.adapt import load_frames
    from clvo.adaptation.config import config_from_overrides
    from clvo.recordings.readers import read_kitti

    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=4, height=128, width=384, seed=2), progress=False)
    ck, cfg = ROOT / "weights" / "clvo_tiny_synth.ckpt", config_from_overrides(["flow=cascade"])
    rec = read_kitti(tmp_path / "r", "00", "auto")
    images = sorted((tmp_path / "r" / "sequences" / "00" / "image_2").glob("*.png"))
    assert 0.6237 / 1.25 < cv2.imread(str(images[0])).mean() / 255 < 0.6237 / 0.8  # the render lies near the level
    assert load_frames(ck, rec, cfg)["exposure_note"] is None
    for f in images:
        cv2.imwrite(str(f), (cv2.imread(str(f)) * 0.4).astype(np.uint8))
    note = load_frames(ck, read_kitti(tmp_path / "r", "00", "auto"), cfg)["exposure_note"]
    assert note is not None and "darker than the 0.62" in note
