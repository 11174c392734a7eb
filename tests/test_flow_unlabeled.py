"""Flow quality without labels (``clvo flow-eval --unlabeled``, for real frames): photometric and
census error after warping, forward-backward consistency."""

import json

import cv2
import numpy as np

from clvo.cli.main import main
from clvo.evaluation.flow import unlabeled_errors

from .conftest import shared


def _texture(h=64, w=192, seed=0):
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur((rng.random((h, w)) * 255).astype(np.float32), (0, 0), 1.2)


def test_the_true_flow_scores_near_zero_and_zero_flow_does_not():
    img1 = _texture()
    img2 = np.roll(img1, 3, axis=1)  # image 1 moved 3 px to the right
    true = np.zeros((64, 192, 2), np.float32)
    true[..., 0] = 3.0
    right = unlabeled_errors(img1, img2, true, -true)
    zero = unlabeled_errors(img1, img2, np.zeros_like(true), np.zeros_like(true))
    assert right["photometric"] < 1e-3 and right["census"] < 0.02 and right["fb_consistent"] > 0.99
    assert zero["photometric"] > 20 * right["photometric"] and zero["census"] > 0.3
    wrong_back = unlabeled_errors(img1, img2, true, true)  # a backward flow that does not undo the forward one
    assert wrong_back["fb_consistent"] < 0.01


def test_census_error_ignores_a_change_of_exposure_that_the_photometric_error_sees():
    img1 = _texture(seed=1)
    img2 = np.roll(img1, -2, axis=0) * 0.6
    flow = np.zeros((64, 192, 2), np.float32)
    flow[..., 1] = -2.0
    e = unlabeled_errors(img1, img2, flow)
    assert e["census"] < 0.02 and e["photometric"] > 0.05 and e["fb_consistent"] is None


def test_cli_scores_real_frames_beside_the_classical_methods(tmp_path):
    root = shared("kitti_mini")
    assert main(["flow-eval", "--data", str(root), "--sequences", "06", "--unlabeled", "--size", "64x192", "--max-pairs", "10",
                 "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "flow_metrics.json").read_text())
    assert m["pairs"] == 10 and set(m["methods"]) == {"zero flow", "DIS (medium)", "Farneback"}
    for name in ("DIS (medium)", "Farneback"):  # real driving frames: any flow method warps better than none
        assert m["methods"][name]["photometric"] < m["methods"]["zero flow"]["photometric"]
        assert m["methods"][name]["census"] < m["methods"]["zero flow"]["census"]
    assert main(["flow-eval", "--data", str(root), "--sequences", "06", "--unlabeled", "--out", str(tmp_path)]) == 2
