"""KITTI's three frame sizes fitted to a model's input, resized or cropped (``data.fit``), with the
intrinsics following: a point's image, found in the model's input by its centroid, lies where the
input's intrinsics project it; a crop keeps pixels square; training and ``clvo infer`` fit a real
clip alike; ``frames.json`` records the window and the intrinsics at the input."""

import json

import numpy as np
import pytest
from omegaconf import OmegaConf

from clvo.recordings.frames import FrameSpec, model_input
from clvo.recordings.recording import Camera, intrinsics
from clvo.training.config import frame_spec, load_config
from clvo.training.data import frame_record

from .conftest import shared
from .test_frame_path import trained_and_inferred
from .test_full_size import SIZES, kitti_tree

KITTI = {"1241x376": (376, 1241, 718.856, 607.19, 185.22), "1242x375": (375, 1242, 721.54, 609.56, 172.85),
         "1226x370": (370, 1226, 707.09, 601.89, 183.11)}  # (H, W, f, cx, cy) of 00, 03 and 04-10's calib.txt


@pytest.mark.parametrize("size", KITTI)
def test_a_crop_is_the_centred_window_of_the_inputs_aspect(size):
    h, w = KITTI[size][:2]
    spec = FrameSpec(192, 640, fit="crop")
    top, left, (ch, cw) = spec.window((h, w))
    assert cw == w and left == 0  # KITTI is wider than 640/192 = 3.33 nowhere: the rows are cut
    assert abs(ch * 640 / 192 - w) <= 640 / 192 / 2 + 1e-9
    assert top == (h - ch) // 2 and top + ch <= h
    assert FrameSpec(192, 640).window((h, w)) == (0, 0, (h, w))
    top, left, (ch, cw) = FrameSpec(64, 128, fit="crop").window((h, w))  # narrower than KITTI: the columns are cut
    assert (top, ch) == (0, h) and abs(cw - 2 * h) <= 1 and left == (w - cw) // 2


def blobs(h: int, w: int, points: np.ndarray, sigma: float = 3.0) -> np.ndarray:
    """A uint8 grey image with a Gaussian spot at each (u, v), pixel centres at integers."""
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float64)
    img = sum(np.exp(-((xs - u) ** 2 + (ys - v) ** 2) / (2 * sigma**2)) for u, v in points)
    return np.round(255 * np.clip(img, 0, 1)).astype(np.uint8)


def centroid(img: np.ndarray, u: float, v: float, r: int = 6) -> np.ndarray:
    y0, x0 = int(round(v)), int(round(u))
    patch = img[y0 - r : y0 + r + 1, x0 - r : x0 + r + 1].astype(np.float64)
    ys, xs = np.mgrid[y0 - r : y0 + r + 1, x0 - r : x0 + r + 1]
    return np.array([(patch * xs).sum(), (patch * ys).sum()]) / patch.sum()


@pytest.mark.parametrize("fit", ["resize", "crop"])
@pytest.mark.parametrize("size", KITTI)
def test_the_intrinsics_follow_the_fit(size, fit):
    h, w, f, cx, cy = KITTI[size]
    cam = Camera(intrinsics(f, f, cx, cy), (h, w))
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(-12, 12, 6), rng.uniform(-2.5, 2.5, 6), rng.uniform(20, 40, 6)])
    uv = (X @ cam.K.T)[:, :2] / X[:, 2:]
    assert (uv[:, 0] > 40).all() and (uv[:, 0] < w - 40).all() and (uv[:, 1] > 40).all() and (uv[:, 1] < h - 40).all()
    spec = FrameSpec(192, 640, fit=fit)
    img = model_input(blobs(h, w, uv), spec)[..., 0]
    K = spec.camera(cam).K
    expected = (X @ K.T)[:, :2] / X[:, 2:]
    found = np.array([centroid(img, u, v) for u, v in expected])
    assert np.abs(found - expected).max() < 0.1
    if fit == "crop":
        top, _, window = spec.window((h, w))
        unshifted = (X @ Camera(cam.K, window).resized((192, 640)).K.T)[:, :2] / X[:, 2:]
        assert np.abs(found - unshifted)[:, 1].min() > 0.4 and top > 0  # the cut rows moved the principal point
        assert K[0, 0] / K[1, 1] == pytest.approx(1.0, abs=2e-3)  # square pixels stay square
    else:
        assert K[0, 0] / K[1, 1] != pytest.approx(1.0, abs=2e-3)


def test_a_bad_fit_names_the_key():
    with pytest.raises(ValueError, match="data.fit"):
        load_config(None, ["data.fit=stretch"])
    with pytest.raises(ValueError, match="data.fit"):
        FrameSpec(64, 192, fit="pad")


def test_a_cropping_model_sees_the_same_real_frames_in_training_and_in_infer(tmp_path, monkeypatch):
    """``data.fit=crop`` reaches the checkpoint's config, and from it the frames infer makes from a
    shared real KITTI clip (1226x370, cropped to 1110x370 for a 64x192 input)."""
    from clvo.training.checkpoint import load_trained

    from .helpers import tiny_checkpoint
    from .test_frame_path import assert_same_tensors

    monkeypatch.chdir(tmp_path)
    root = shared("kitti_mini")
    cfg = OmegaConf.to_container(OmegaConf.structured(load_config(None, ["data.fit=crop"])))
    assert FrameSpec.of(cfg).fit == "crop" and frame_spec(load_config(None, [])).fit == "resize"
    _, _, cfg = load_trained(tiny_checkpoint(tmp_path / "c.ckpt", cache_dir=tmp_path / "cache", fit="crop"))
    spec = FrameSpec.of(cfg)
    assert spec == FrameSpec(64, 192, fit="crop")
    train, infer = trained_and_inferred(root, "06", tmp_path / "cache", spec)
    assert_same_tensors(train, infer)
    resized, _ = trained_and_inferred(root, "06", tmp_path / "cache")
    assert not np.array_equal(train, resized)  # another cache file, not the resized one reused


@pytest.mark.parametrize("fit", ["resize", "crop"])
def test_frames_json_records_the_window_and_the_intrinsics_at_the_input(tmp_path, fit):
    kitti_tree(tmp_path, {"00": 1, "03": 1, "04": 1})
    record = json.loads(json.dumps(frame_record(str(tmp_path), ["00", "03", "04"], FrameSpec(192, 640, fit=fit), "auto")))
    for name, r in record.items():
        h, w, f = SIZES[name]  # kitti_tree's calib.txt: principal point at (w / 2, h / 2)
        top, ch = ((h - round(w * 0.3)) // 2, round(w * 0.3)) if fit == "crop" else (0, h)
        assert r["source"] == [h, w] and r["fit"] == fit and r["window"] == [top, 0, ch, w]
        assert r["focal_px_at_input"] == pytest.approx([f * 640 / w, f * 192 / ch])
        assert r["principal_px_at_input"] == pytest.approx([(w / 2 + 0.5) * 640 / w - 0.5, (h / 2 - top + 0.5) * 192 / ch - 0.5])
