"""``result.zip`` (what ``clvo metrics --out`` and every ``clvo reproduce`` run save) read back
as the evaluation it was, and ``clvo compare`` on several of them: its numbers are each result's
own, it orders a better estimate better, marks what a result lacks and names a bad file."""

import json
import zipfile

import numpy as np
import pytest

from clvo.cli.main import main
from clvo.evaluation import mean_errors, segment_errors
from clvo.evaluation.result import Result
from clvo.io import read_kitti_poses, write_kitti_poses

from .helpers import car_path, noisy_estimate

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """Two estimates of sequences 00 and 01 (1,200 and 900 frames of car motion): one drifting
    three times more than the other; the worse one lacks 01."""
    root = tmp_path_factory.mktemp("compare")
    (root / "gt").mkdir()
    for name, n, seed in (("00", 1200, 0), ("01", 900, 3)):
        gt = car_path(n, seed)
        write_kitti_poses(root / "gt" / f"{name}.txt", gt)
        write_kitti_poses(root / "good" / f"{name}.txt", noisy_estimate(gt, seed + 1, 0.02, 2e-4))
        if name == "00":
            write_kitti_poses(root / "bad" / f"{name}.txt", noisy_estimate(gt, seed + 1, 0.06, 6e-4))
    for est, label in (("good", "good VO"), ("bad", "bad VO")):
        assert main(["metrics", "--gt", str(root / "gt"), "--est", str(root / est), "--out", str(root / f"m_{est}"), "--label", label]) == 0
    return root


def test_a_result_reads_back_as_the_evaluation_it_was(evaluated):
    res = Result.load(evaluated / "m_good" / "result.zip")
    assert res.metrics == json.loads((evaluated / "m_good" / "metrics.json").read_text())
    assert res.label == "good VO" and set(res.arrays) == {"00", "01"}
    for name in ("00", "01"):
        gt, est = (read_kitti_poses(evaluated / d / f"{name}.txt").poses for d in ("gt", "good"))
        a = res.arrays[name]
        assert np.array_equal(a["gt"], gt) and np.array_equal(a["est"], est)  # --align none: the poses as read
        assert np.allclose(a["ate_errors"], np.linalg.norm(gt[:, :3, 3] - est[:, :3, 3], axis=1))
        seg = segment_errors(gt, est)
        assert np.array_equal(a["segments"].t_err, seg.t_err) and np.array_equal(a["segments"].first_frame, seg.first_frame)
        assert mean_errors(a["segments"])[0] * 100 == pytest.approx(res.metrics["sequences"][name]["t_err_pct"], rel=1e-12)
    with zipfile.ZipFile(evaluated / "m_good" / "result.zip") as zf:  # plain zip and .npy, readable without clvo
        assert {"metrics.json", "info.json", "arrays/00/est.npy", "arrays/01/segments/t_err.npy"} <= set(zf.namelist())


def test_compare_puts_each_results_own_numbers_side_by_side(evaluated, capsys):
    out = evaluated / "cmp"
    assert main(["compare", str(evaluated / "m_good"), str(evaluated / "m_bad" / "result.zip"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "sequence 00" in printed and "sequence 01" in printed and "good VO" in printed and "bad VO" in printed
    table = json.loads((out / "compare.json").read_text())["table"]
    good, bad = (json.loads((evaluated / f"m_{e}" / "metrics.json").read_text()) for e in ("good", "bad"))
    assert table["00"]["good VO"]["t_err_pct"] == good["sequences"]["00"]["t_err_pct"]
    assert table["00"]["bad VO"]["ate_rmse_m"] == bad["sequences"]["00"]["ate_rmse_m"]
    assert table["00"]["bad VO"]["t_err_pct"] > 2 * table["00"]["good VO"]["t_err_pct"]
    assert "bad VO" not in table["01"]  # it has no 01: shown as -, not as another's number
    assert table["mean of sequences"]["good VO"]["t_err_pct"] == pytest.approx(good["mean_of_sequences"]["t_err_pct"])
    assert "| bad VO | - |" in (out / "compare.md").read_text()
    for name in ("00", "01"):
        assert (out / f"compare_{name}.png").read_bytes()[:8] == PNG_MAGIC
    assert main(["compare", str(evaluated / "m_good"), str(evaluated / "m_bad"), "--out", str(out)]) == 2  # an earlier comparison
    assert "--overwrite" in capsys.readouterr().err


def test_compare_labels_and_bad_input(evaluated, tmp_path, capsys):
    assert main(["compare", str(evaluated / "m_good"), str(evaluated / "m_good"), "--labels", "a"]) == 2
    assert "--labels gives 1 names for 2 results" in capsys.readouterr().err
    assert main(["compare", str(evaluated / "m_good"), str(evaluated / "m_good")]) == 0
    assert "good VO [1]" in capsys.readouterr().out  # the same label twice is told apart
    bad = tmp_path / "result.zip"
    bad.write_text("not a zip")
    assert main(["compare", str(bad)]) == 2
    assert str(bad) in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "missing.zip")]) == 2
    assert "missing.zip: no such result file" in capsys.readouterr().err
