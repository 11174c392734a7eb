"""Cameras of other fields of view: ``clvo synth --fov`` renders them, and a model that knows the
range its training cameras spanned (``data.fov``) gets a wider camera's frames with its centre cut
out to that range, through every road frames take (training's cache, ``clvo infer``), the
intrinsics following. The expected angles come from the pinhole model (fov = 2 atan(w / 2f)), not
from the code under test."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from clvo.cli.infer import frames_from
from clvo.cli.main import build_parser
from clvo.io import read_kitti_calib
from clvo.recordings.frames import FrameSpec, model_input
from clvo.recordings.recording import Camera
from clvo.synth import SynthConfig, generate_dataset
from clvo.synth.generate import check_config
from clvo.training.data import load_sequences

RANGE = (69.3, 94.4)
ROOT = Path(__file__).resolve().parents[1]


def degrees_across(K: np.ndarray, width: int) -> float:
    return float(np.degrees(2 * np.arctan(width / (2 * K[0, 0]))))


def middle(lo: float, hi: float) -> float:
    """The field of view whose focal length is the geometric mean of the range's ends'."""
    return float(np.degrees(2 * np.arctan(np.sqrt(np.tan(np.radians(lo) / 2) * np.tan(np.radians(hi) / 2)))))


@pytest.mark.parametrize("fov", [55.0, 81.6, 120.0])
def test_synth_fov_renders_a_camera_that_many_degrees_across(tmp_path, fov):
    generate_dataset(tmp_path, SynthConfig(sequences=["00"], frames=2, height=64, width=192, fov=fov, seed=1), progress=False)
    P = read_kitti_calib(tmp_path / "sequences" / "00" / "calib.txt")["P0"]
    assert degrees_across(P[:3, :3], 192) == pytest.approx(fov, abs=1e-6)


def test_synth_fov_outside_a_pinhole_range_is_refused():
    with pytest.raises(ValueError, match="--fov"):
        check_config(SynthConfig(fov=170.0))


def test_a_wider_camera_is_cut_to_the_middle_of_the_range_about_its_centre():
    spec = FrameSpec(64, 192, fov=RANGE)
    cam = Camera.from_fov((360, 1080), 110.0)
    top, left, (h, w) = spec.window(cam.size, cam.K)
    assert (top, left) == ((360 - h) // 2, (1080 - w) // 2) and h / w == pytest.approx(360 / 1080, rel=0.01)
    assert degrees_across(spec.camera(cam).K, 192) == pytest.approx(middle(*RANGE), abs=0.1)
    assert middle(*RANGE) == pytest.approx(81.6, abs=0.1)  # KITTI's own camera, 1241 pixels at 718.856
    bound = dataclasses.replace(spec, fov_to="bound")
    assert degrees_across(bound.camera(cam).K, 192) == pytest.approx(RANGE[1], abs=0.1)


def test_a_camera_inside_the_range_and_a_narrower_one_are_left_as_they_are():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (360, 1080, 3), dtype=np.uint8)
    plain = FrameSpec(64, 192)
    for fov in (60.0, 80.0, 94.0):
        cam = Camera.from_fov((360, 1080), fov)
        spec = FrameSpec(64, 192, fov=RANGE)
        assert spec.window(cam.size, cam.K) == (0, 0, (360, 1080))
        assert np.array_equal(model_input(img, spec, cam.K), model_input(img, plain))


def test_a_narrower_camera_shrinks_inside_a_mirrored_border_where_asked():
    spec = FrameSpec(64, 192, fov=RANGE, fov_to="bound", fov_pad="reflect")
    cam = Camera.from_fov((120, 360), 55.0)
    top, left, (h, w) = spec.window(cam.size, cam.K)
    assert top < 0 and left < 0 and h > 120 and w > 360
    assert degrees_across(spec.camera(cam).K, 192) == pytest.approx(RANGE[0], abs=0.2)
    img = np.arange(120 * 360, dtype=np.int64).reshape(120, 360).astype(np.uint8)
    out = spec.fitted(img, cam.K)
    assert out.shape == (h, w)
    assert np.array_equal(out[-top : -top + 120, -left : -left + 360], img)
    assert np.array_equal(out[-top : -top + 120, -left - 1], img[:, 1])  # mirrored about the first column
    black = dataclasses.replace(spec, fov_pad="constant").fitted(img, cam.K)
    assert (black[:, : -left] == 0).all()


def test_frame_spec_reads_the_field_of_view_from_a_config():
    cfg = {"model": {"height": 64, "width": 192}, "data": {"fov": [69.3, 94.4], "fov_to": "bound", "fov_pad": "reflect"}}
    assert FrameSpec.of(cfg) == FrameSpec(64, 192, fov=(69.3, 94.4), fov_to="bound", fov_pad="reflect")
    assert FrameSpec.of({"model": {"height": 64, "width": 192}, "data": {}}).fov is None  # a checkpoint from before data.fov
    with pytest.raises(ValueError, match="data.fov"):
        FrameSpec(64, 192, fov=(95.0, 70.0))
    with pytest.raises(ValueError, match="data.fov_pad"):
        FrameSpec(64, 192, fov=RANGE, fov_pad="wrap")


def test_the_shipped_model_knows_the_range_its_renders_spanned():
    """weights/clvo_tiny_synth.md: the randomized look's focal lengths, 0.8-1.25 x KITTI's."""
    from clvo.training.checkpoint import load_trained

    _, _, cfg = load_trained(ROOT / "weights" / "clvo_tiny_synth.ckpt")
    spec = FrameSpec.of(cfg)
    kitti = lambda s: float(np.degrees(2 * np.arctan(1241 / (2 * 718.856 * s))))
    assert spec.fov == pytest.approx((kitti(1.25), kitti(0.8)), abs=0.06)
    assert (spec.fov_to, spec.fov_pad) == ("middle", "none")


def test_training_and_infer_cut_a_wide_camera_alike(tmp_path, capsys):
    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00"], frames=4, height=128, width=384, fov=115.0, seed=2), progress=False)
    spec = FrameSpec(64, 192, fov=RANGE)
    train = np.asarray(load_sequences(str(tmp_path / "r"), ["00"], spec, "auto", str(tmp_path / "cache"), progress=False)[0].frames)
    uncut = np.asarray(load_sequences(str(tmp_path / "r"), ["00"], FrameSpec(64, 192), "auto", str(tmp_path / "cache"), progress=False)[0].frames)
    seq = tmp_path / "r" / "sequences" / "00"
    args = build_parser().parse_args(["infer", "--checkpoint", "unused", "--from", "kitti", str(seq), "--out", "unused"])
    infer = np.stack([f for _, f in frames_from(args, spec)])
    assert np.array_equal(train, infer)
    assert not np.array_equal(train, uncut)  # cut, and cached apart from the uncut frames
    folder = build_parser().parse_args(["infer", "--checkpoint", "unused", "--images", str(seq / "image_2"), "--out", "unused"])
    as_they_come = np.stack([f for _, f in frames_from(folder, spec)])
    assert np.array_equal(as_they_come, uncut)  # no intrinsics given: nothing to cut by
    assert "no --fov or --intrinsics" in capsys.readouterr().err
    told = build_parser().parse_args(["infer", "--checkpoint", "unused", "--images", str(seq / "image_2"), "--fov", "115", "--out", "unused"])
    assert np.array_equal(np.stack([f for _, f in frames_from(told, spec)]), train)
    assert "115.0 degrees across, wider than the 69.3-94.4 this model trained on: its centre is cut out to 81.6" in capsys.readouterr().err


def test_the_note_says_what_happens_to_each_camera():
    from clvo.recordings.frames import fov_note

    spec = FrameSpec(64, 192, fov=RANGE)
    assert fov_note(spec, Camera.from_fov((128, 384), 80.0)) is None
    assert fov_note(FrameSpec(64, 192), Camera.from_fov((128, 384), 120.0)) is None  # no range known
    assert "narrower" in fov_note(spec, Camera.from_fov((128, 384), 60.0)) and "as it comes" in fov_note(spec, Camera.from_fov((128, 384), 60.0))
    bordered = fov_note(dataclasses.replace(spec, fov_to="bound", fov_pad="reflect"), Camera.from_fov((128, 384), 60.0))
    assert "reflect border to 69.3" in bordered


def test_a_camera_inside_the_range_keeps_its_cache_file():
    from clvo.training.frame_cache import spec_tags

    for fov, cut in ((81.6, False), (94.0, False), (60.0, False), (110.0, True)):
        cam = Camera.from_fov((128, 384), fov)
        tags = spec_tags(FrameSpec(64, 192, fov=RANGE), cam)
        assert (tags != spec_tags(FrameSpec(64, 192))) == cut, fov
    wide, narrow = Camera.from_fov((128, 384), 110.0), Camera.from_fov((128, 384), 60.0)
    reflect = FrameSpec(64, 192, fov=RANGE, fov_pad="reflect")
    assert spec_tags(reflect, wide) == spec_tags(FrameSpec(64, 192, fov=RANGE), wide)  # a cut pads nothing: no border in its name
    assert spec_tags(reflect, narrow)[-1].endswith("_reflect")  # a bordered one names its border


def test_eval_predicts_every_sequence_with_and_without_the_field_of_view(tmp_path):
    """``clvo eval``'s predictions (``predict_sequences``) over two sequences of a wide camera: the
    frames cut where the checkpoint knows its range, as they come where it does not."""
    from clvo.training.predict import predict_sequences

    from .helpers import tiny_checkpoint

    generate_dataset(tmp_path / "r", SynthConfig(sequences=["00", "01"], frames=4, height=128, width=384, fov=115.0, seed=2), progress=False)
    for fov in (None, list(RANGE)):
        cache = tmp_path / f"cache-{fov is not None}"
        ck = tiny_checkpoint(tmp_path / f"m-{fov is not None}.ckpt", cache_dir=cache, fov=fov)
        files = predict_sequences(ck, str(tmp_path / "r"), ["00", "01"], tmp_path / f"out-{fov is not None}", device="cpu")
        assert sorted(files) == ["00", "01"] and all(f.exists() for f in files.values())
        assert sorted("_fov" in p.name for p in cache.glob("*.npy")) == [fov is not None] * 2


@pytest.fixture(autouse=True)
def _cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # nothing here may write into the clone


def test_fov_range_spreads_the_randomized_cameras_and_keeps_every_other_draw():
    from clvo.synth.generate import sequence_look

    base = SynthConfig(look="randomized", seed=1000)
    wide = dataclasses.replace(base, fov_range=(55.0, 110.0))
    spans = []
    for i in range(40):
        a, b = sequence_look(base, i), sequence_look(wide, i)
        assert dataclasses.replace(b, focal_scale=a.focal_scale) == a
        spans.append((kitti_fov(a.focal_scale), kitti_fov(b.focal_scale)))
    old, new = np.array(spans).T
    assert 69.3 <= old.min() and old.max() <= 94.4
    assert 55.0 <= new.min() and new.max() <= 110.0 and new.max() - new.min() > 35  # the wider span, and used
    assert np.all(np.diff(new[np.argsort(old)]) > 0)  # each camera keeps its place: a wider one stays wider


def test_fov_range_needs_the_randomized_look():
    with pytest.raises(ValueError, match="--fov-range"):
        check_config(SynthConfig(fov_range=(55.0, 110.0)))


def kitti_fov(focal_scale: float) -> float:
    return float(np.degrees(2 * np.arctan(1241 / (2 * 718.856 * focal_scale))))
