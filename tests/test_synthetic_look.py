"""The randomized look (``clvo synth --preset randomized``): its cameras are written as they were
rendered, its frames are wider in appearance than the plain look's, and its options (grey,
motion blur, photo textures) do what they say."""

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from clvo.cli.main import main
from clvo.io import read_kitti_calib, read_kitti_poses
from clvo.synth import generate_dataset
from clvo.synth.camera import KITTI_K, KITTI_SIZE
from clvo.synth.generate import PRESETS, SequenceRenderer, preset_config

from .test_synthetic import _digest, written_and_expected_flow


@pytest.fixture(scope="module")
def randomized(tmp_path_factory):
    root = tmp_path_factory.mktemp("look")
    cfg = preset_config("randomized", ["00", "01", "02", "03"], 8, height=64, width=192, depth=True, flow=True, seed=5)
    manifest = generate_dataset(root / "a", cfg, progress=False)
    return root, cfg, manifest


def test_every_sequence_has_its_own_camera_and_the_files_say_which(randomized):
    root, _, manifest = randomized
    looks = [manifest["sequences"][s]["look"] for s in ("00", "01", "02", "03")]
    assert len({round(lk["focal_scale"], 6) for lk in looks}) == 4 and max(abs(lk["pitch_deg"]) for lk in looks) > 0.5
    for name, look in zip(("00", "01", "02", "03"), looks):
        d = root / "a" / "sequences" / name
        K = read_kitti_calib(d / "calib.txt")["P2"][:, :3]
        f = KITTI_K[0, 0] * 192 / KITTI_SIZE[1] * look["focal_scale"]
        assert K[0, 0] == pytest.approx(f, rel=1e-9) and K[1, 1] == pytest.approx(f * look["aspect"], rel=1e-9)
        assert np.array_equal(read_kitti_poses(root / "a" / "poses" / f"{name}.txt").poses[0], np.eye(4))
        img = cv2.imread(str(d / "image_2" / "000003.png"), cv2.IMREAD_UNCHANGED)
        assert img.ndim == (2 if look["grey"] else 3), f"sequence {name}: grey={look['grey']} but the PNG has shape {img.shape}"


def test_written_poses_and_intrinsics_explain_the_rendered_flow(randomized):
    """A pitched camera of another focal length and pixel aspect: the flow the renderer wrote
    must be the written depth moved by the written poses through the written K."""
    root, _, manifest = randomized
    name = max(("00", "01", "02", "03"), key=lambda s: abs(manifest["sequences"][s]["look"]["pitch_deg"]))
    flow, expected, both = written_and_expected_flow(root / "a", name, 6)
    assert both.mean() > 0.4
    err = np.linalg.norm(flow - expected, axis=-1)[both]
    assert np.percentile(err, 99) < 0.05
    assert np.abs(flow[both]).max() > 0.2


def _appearance(root: Path, frame: int) -> tuple[float, float]:
    """Mean horizontal gradient and mean std of the grey frames at 64x192, over every sequence."""
    grads, stds = [], []
    for f in sorted(root.glob(f"sequences/*/image_2/{frame:06d}.png")):
        g = cv2.resize(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE).astype(np.float32), (192, 64), interpolation=cv2.INTER_AREA)
        grads.append(np.abs(np.diff(g, axis=1)).mean())
        stds.append(g.std())
    return float(np.mean(grads)), float(np.mean(stds))


def test_randomized_frames_have_more_contrast_and_gradient_than_plain_ones(tmp_path):
    """The plain look has about half the contrast and a third of the gradient of real KITTI
    frames (benchmarks/appearance_gap.py); the randomized look moves both towards them, its
    open-country streets (less structure) holding the gradient's gain down (measured on 12
    streets, frames 20-39: mean |dx| 5.3 -> 6.2 grey levels, std 33 -> 54; real KITTI 06 and 01 at
    this size: 11.8 and 6.9, 54 and 68)."""
    seqs = [f"{i:02d}" for i in range(12)]
    generate_dataset(tmp_path / "plain", preset_config("demo", seqs, 2, seed=11), progress=False, workers=2)
    generate_dataset(tmp_path / "rand", preset_config("randomized", seqs, 2, seed=11, motion_blur=0.0), progress=False, workers=2)
    (g_plain, s_plain), (g_rand, s_rand) = _appearance(tmp_path / "plain", 1), _appearance(tmp_path / "rand", 1)
    assert g_rand > 1.08 * g_plain and s_rand > 1.35 * s_plain, (g_plain, g_rand, s_plain, s_rand)


def test_randomized_same_seed_same_bytes_with_motion_blur(tmp_path):
    cfg = preset_config("randomized", ["00", "01"], 4, height=64, width=192, stereo=True, motion_blur=0.5, seed=3)
    generate_dataset(tmp_path / "a", cfg, progress=False)
    generate_dataset(tmp_path / "b", cfg, progress=False, workers=2)
    assert _digest(tmp_path / "a") == _digest(tmp_path / "b")
    assert all(s["look"]["motion_blur"] == 0.5 for s in json.loads((tmp_path / "a" / "manifest.json").read_text())["sequences"].values())


def test_motion_blur_smears_a_moving_frame():
    cfg = preset_config("demo", ["00"], 120, height=64, width=192, seed=2, motion_blur=0.0, photometric=False)
    sharp = SequenceRenderer(cfg, 0, 120, Path("unused"))
    blurred = SequenceRenderer(dataclasses.replace(cfg, motion_blur=0.8), 0, 120, Path("unused"))
    speed = np.linalg.norm(np.diff(sharp.path.poses[:, :3, 3], axis=0), axis=1)
    k = int(np.argmax(speed))
    assert speed[k] > 0.5  # metres a frame
    rgb, _ = sharp.renderer.render(sharp.path.poses[k])
    a, b = sharp._blurred(rgb, k, np.eye(4)), blurred._blurred(rgb, k, np.eye(4))
    assert np.array_equal(a, rgb)
    grad = lambda img: np.abs(np.diff(img.mean(-1), axis=0)).mean() + np.abs(np.diff(img.mean(-1), axis=1)).mean()
    assert grad(b) < 0.95 * grad(a)


def test_photo_textures_change_the_surfaces_not_the_layout(tmp_path, capsys):
    photos = tmp_path / "photos"
    photos.mkdir()
    rng = np.random.default_rng(0)
    cv2.imwrite(str(photos / "a.png"), (rng.random((300, 400)) > 0.5).astype(np.uint8) * 255)
    cv2.imwrite(str(photos / "b.jpg"), cv2.GaussianBlur((rng.random((200, 500)) * 255).astype(np.uint8), (0, 0), 3))
    base = preset_config("demo", ["00"], 3, height=64, width=192, seed=4)
    generate_dataset(tmp_path / "plain", base, progress=False)
    generate_dataset(tmp_path / "photo", dataclasses.replace(base, textures=str(photos)), progress=False)
    frame = "sequences/00/image_2/000002.png"
    assert (tmp_path / "plain" / frame).read_bytes() != (tmp_path / "photo" / frame).read_bytes()
    assert (tmp_path / "plain" / "poses" / "00.txt").read_text() == (tmp_path / "photo" / "poses" / "00.txt").read_text()

    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["synth", "--out", str(tmp_path / "x"), "--size", "64x128", "--frames", "2", "--textures", str(empty)]) == 2
    assert "no .png or .jpg photos" in capsys.readouterr().err
    assert main(["synth", "--out", str(tmp_path / "y"), "--size", "64x128", "--frames", "2", "--motion-blur", "2"]) == 2
    assert "--motion-blur" in capsys.readouterr().err


def test_grey_and_colour_override_the_look(tmp_path):
    out = tmp_path / "g"
    assert main(["synth", "--out", str(out), "--preset", "randomized", "--sequences", "00-02", "--frames", "2", "--size", "64x128",
                 "--colour", "--no-progress"]) == 0
    assert all(cv2.imread(str(f), cv2.IMREAD_UNCHANGED).ndim == 3 for f in out.glob("sequences/*/image_2/*.png"))
    assert main(["synth", "--out", str(out), "--sequences", "00", "--frames", "2", "--size", "64x128", "--grey", "--overwrite",
                 "--no-progress"]) == 0
    assert all(cv2.imread(str(f), cv2.IMREAD_UNCHANGED).ndim == 2 for f in out.glob("sequences/*/image_2/*.png"))
    assert PRESETS["randomized"].look == "randomized"
    assert main(["synth", "--out", str(out), "--preset", "flow-street", "--look", "randomized", "--sequences", "00", "--frames", "2",
                 "--size", "64x128", "--overwrite", "--no-progress"]) == 0
    look = json.loads((out / "manifest.json").read_text())["sequences"]["00"]["look"]
    assert look["focal_scale"] != 1.0 and (out / "sequences" / "00" / "flow" / "000000.png").is_file()
