"""``clvo metrics`` end to end: tables, metrics.json layout, plots, errors and start-up imports."""

import json
import subprocess
import sys

import numpy as np
import pytest

from clvo.cli.main import main
from clvo.io import write_kitti_poses

from .conftest import shared
from .helpers import car_path, noisy_estimate

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def example_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("metrics")
    gt, est = shared("kitti_poses"), shared("results", "kitti_odom_eval_example_1")
    code = main(["metrics", "--gt", str(gt), "--est", str(est), "--seqs", "09", "10", "--out", str(out)])
    assert code == 0
    return out, json.loads((out / "metrics.json").read_text())


def test_metrics_json_layout(example_run):
    _, m = example_run
    assert m["protocol"] == "devkit" and m["precision"] == "float32"
    assert set(m["sequences"]) == {"09", "10"}
    for s in m["sequences"].values():
        for key in ("t_err_pct", "r_err_deg_per_100m", "r_err_deg_per_m", "segments", "path_length_m", "ate_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"):
            assert key in s
        assert s["r_err_deg_per_100m"] == pytest.approx(100 * s["r_err_deg_per_m"])
    for key in ("t_err_pct", "r_err_deg_per_100m", "r_err_deg_per_m", "segments"):
        assert key in m["pooled"]
    # KITTI 09 and 10 are 1705 m and 920 m long.
    assert m["sequences"]["09"]["path_length_m"] == pytest.approx(1705, abs=1)
    assert m["sequences"]["10"]["path_length_m"] == pytest.approx(919.5, abs=1)


def test_pooled_is_segment_weighted_and_mean_is_sequence_weighted(example_run):
    _, m = example_run
    s9, s10 = m["sequences"]["09"], m["sequences"]["10"]
    assert m["pooled"]["segments"] == s9["segments"] + s10["segments"]
    weighted = (s9["t_err_pct"] * s9["segments"] + s10["t_err_pct"] * s10["segments"]) / m["pooled"]["segments"]
    assert m["pooled"]["t_err_pct"] == pytest.approx(weighted, rel=1e-5)
    assert m["mean_of_sequences"]["t_err_pct"] == pytest.approx((s9["t_err_pct"] + s10["t_err_pct"]) / 2)
    assert m["pooled"]["t_err_pct"] != pytest.approx(m["mean_of_sequences"]["t_err_pct"], rel=1e-3)


def test_writes_markdown_and_real_pngs(example_run):
    out, _ = example_run
    md = (out / "metrics.md").read_text()
    assert "| 09 |" in md and "pooled (devkit stats.txt)" in md and "mean of sequences (paper avg)" in md
    for name in ("trajectory_09.png", "trajectory_10.png", "errors_vs_length.png", "ate_cdf.png"):
        data = (out / name).read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 10_000


def test_kitti_odom_eval_protocol_through_the_cli(tmp_path, capsys):
    code = main(["metrics", "--gt", str(shared("kitti_poses")), "--est", str(shared("results", "kitti_odom_eval_example_0")),
                 "--protocol", "kitti-odom-eval", "--align", "7dof", "--out", str(tmp_path), "--no-plots"])
    assert code == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    # kitti-odom-eval's published 7dof numbers for example 0 (../shared/data/README.md).
    assert m["sequences"]["09"]["t_err_pct"] == pytest.approx(2.884112511407129, rel=1e-9)
    assert m["sequences"]["10"]["rpe_mean_deg"] == pytest.approx(0.06626406473816236, rel=1e-9)
    assert "RPE mean (m)" in capsys.readouterr().out


def test_short_sequence_reports_no_number(tmp_path, capsys):
    gt = car_path(60, seed=0)
    write_kitti_poses(tmp_path / "gt" / "00.txt", gt)
    write_kitti_poses(tmp_path / "est" / "00.txt", noisy_estimate(gt))
    assert main(["metrics", "--gt", str(tmp_path / "gt"), "--est", str(tmp_path / "est"), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    m = json.loads((tmp_path / "o" / "metrics.json").read_text())
    s = m["sequences"]["00"]
    assert s["t_err_pct"] is None and s["segments"] == 0 and "shorter than 100 m" in s["note"]
    assert m["pooled"]["t_err_pct"] is None
    assert s["ate_rmse_m"] > 0
    assert "shorter than 100 m" in capsys.readouterr().out


def test_pose_count_mismatch_names_both_files(tmp_path, capsys):
    gt = car_path(300)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", gt[:-5])
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt")]) == 2
    err = capsys.readouterr().err
    assert "est.txt" in err and "gt.txt" in err and "295 poses" in err and "300" in err
    assert "Traceback" not in err


def test_missing_sequence_names_both_paths(tmp_path, capsys):
    write_kitti_poses(tmp_path / "gt" / "00.txt", car_path(20))
    write_kitti_poses(tmp_path / "est" / "00.txt", car_path(20))
    assert main(["metrics", "--gt", str(tmp_path / "gt"), "--est", str(tmp_path / "est"), "--seqs", "00", "01"]) == 2
    err = capsys.readouterr().err
    assert "sequence 01" in err and str(tmp_path / "gt" / "01.txt") in err and str(tmp_path / "est" / "01.txt") in err


def test_gaps_are_refused_by_the_devkit_protocol(tmp_path, capsys):
    gt = car_path(50)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", gt[5:], frame_ids=np.arange(5, 50))
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt")]) == 2
    assert "--protocol kitti-odom-eval" in capsys.readouterr().err


def test_malformed_file_error_names_file_and_line(tmp_path, capsys):
    write_kitti_poses(tmp_path / "gt.txt", car_path(20))
    lines = (tmp_path / "gt.txt").read_text().splitlines()
    lines[6] = lines[6].replace("e", "x", 1)
    (tmp_path / "est.txt").write_text("\n".join(lines))
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt")]) == 2
    assert f"{tmp_path / 'est.txt'}:7:" in capsys.readouterr().err


def test_tum_format_with_association(tmp_path):
    g, e = shared("tum_euroc", "freiburg1_xyz-groundtruth.txt"), shared("tum_euroc", "freiburg1_xyz-rgbdslam.txt")
    assert main(["metrics", "--gt", str(g), "--est", str(e), "--format", "tum", "--align", "6dof", "--out", str(tmp_path), "--no-plots"]) == 0
    s = json.loads((tmp_path / "metrics.json").read_text())["sequences"]["freiburg1_xyz-rgbdslam"]
    assert s["t_err_pct"] is None and "associated" in s["note"]
    assert 0 < s["ate_rmse_m"] < 0.1  # RGBD-SLAM on fr1/xyz is accurate to a few cm


def test_metrics_command_does_not_import_torch(tmp_path):
    gt = car_path(150)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", noisy_estimate(gt))
    code = (
        "import sys; from clvo.cli.main import main; "
        f"rc = main(['metrics', '--gt', r'{tmp_path / 'gt.txt'}', '--est', r'{tmp_path / 'est.txt'}', '--out', r'{tmp_path / 'o'}']); "
        "assert rc == 0; assert 'torch' not in sys.modules, 'torch was imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def test_console_script_runs(tmp_path):
    exe = __import__("shutil").which("clvo", path=str(__import__("pathlib").Path(sys.executable).parent))
    if exe is None:
        pytest.skip("clvo console script is not installed next to this Python")
    out = subprocess.run([exe, "metrics", "--help"], capture_output=True, text=True, check=True).stdout
    assert "--protocol" in out


@pytest.mark.parametrize("align", ["7dof", "scale", "scale_7dof"])
def test_an_estimate_that_stands_still_is_scored_and_flagged(tmp_path, capsys, align):
    """A model that predicts no motion writes identity poses: every alignment with scale used to
    divide 0 by 0 ("SVD did not converge"). It is scored as a point at the ground truth's mean
    (under 7dof) or left in place, and said to stand still."""
    gt = car_path(200, seed=2)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", np.tile(np.eye(4), (200, 1, 1)))
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt"), "--align", align, "--out", str(tmp_path / "o"),
                 "--no-plots"]) == 0
    s = json.loads((tmp_path / "o" / "metrics.json").read_text())["sequences"]["est"]
    spread = np.sqrt(np.mean(np.sum((gt[:, :3, 3] - gt[:, :3, 3].mean(0)) ** 2, axis=1)))
    assert s["ate_rmse_sim3_m"] == pytest.approx(spread, rel=1e-9)
    assert s["ate_rmse_none_m"] == pytest.approx(np.sqrt(np.mean(np.sum(gt[:, :3, 3] ** 2, axis=1))), rel=1e-9)
    assert s["path_length_ratio"] == 0.0
    assert any("stands still" in w for w in s["warnings"])
    assert "stands still" in capsys.readouterr().out


def test_a_sim3_alignment_that_shrinks_the_estimate_is_flagged(tmp_path, capsys):
    """An estimate whose motion does not match the ground truth's (swinging 20 m sideways while
    the car drives on) is shrunk by Sim(3) towards the ground truth's mean: flagged; a good
    estimate at half scale is not."""
    gt = car_path(300, seed=4)
    est = np.tile(np.eye(4), (300, 1, 1))
    est[:, 0, 3] = 20 * np.sin(np.arange(300) / 2.0)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", est)
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt"), "--align", "7dof", "--out", str(tmp_path / "o"),
                 "--no-plots"]) == 0
    s = json.loads((tmp_path / "o" / "metrics.json").read_text())["sequences"]["est"]
    assert s["alignment"]["scale"] < 0.25
    assert any("shrinks the estimate" in w for w in s["warnings"])
    assert "warning, est: the 7dof alignment" in capsys.readouterr().out
    write_kitti_poses(tmp_path / "est.txt", noisy_estimate(gt, scale=0.5))
    assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt"), "--align", "7dof", "--out", str(tmp_path / "o"),
                 "--no-plots", "--overwrite"]) == 0
    s = json.loads((tmp_path / "o" / "metrics.json").read_text())["sequences"]["est"]
    assert "warnings" not in s and s["path_length_ratio"] == pytest.approx(0.5, rel=0.05)


@pytest.mark.parametrize("protocol", ["devkit", "kitti-odom-eval"])
def test_ate_of_each_alignment_is_of_the_estimate_as_given_whatever_align_says(tmp_path, protocol):
    """``ate_rmse_none_m`` / ``_se3_m`` / ``_sim3_m`` are evo_ape's three numbers of the file as
    written (they used to be computed after ``--align``, so with ``--align 7dof`` all three were the
    Sim(3) value); ``ate_rmse_m`` is the one after ``--align``."""
    from clvo.evaluation import ate

    gt = car_path(250, seed=5)
    est = noisy_estimate(gt, scale=0.7)
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", est)
    res = {}
    for align in ("none", "7dof"):
        assert main(["metrics", "--gt", str(tmp_path / "gt.txt"), "--est", str(tmp_path / "est.txt"), "--align", align, "--protocol", protocol,
                     "--out", str(tmp_path / align), "--no-plots"]) == 0
        res[align] = json.loads((tmp_path / align / "metrics.json").read_text())["sequences"]["est"]
    for name in ("none", "se3", "sim3"):
        assert res["none"][f"ate_rmse_{name}_m"] == pytest.approx(ate(gt, est, name)[0], rel=1e-9)
        assert res["7dof"][f"ate_rmse_{name}_m"] == pytest.approx(res["none"][f"ate_rmse_{name}_m"], rel=1e-9)
    assert res["none"]["ate_rmse_none_m"] > 3 * res["none"]["ate_rmse_sim3_m"]
    assert res["7dof"]["ate_rmse_m"] == pytest.approx(res["none"]["ate_rmse_sim3_m"], rel=1e-9)


def test_short_sequence_gets_no_empty_length_plot_and_no_plots_clears_old_ones(tmp_path, capsys):
    """A recording under 100 m has no KITTI segment: its errors-against-length plot would be empty axes
    (and matplotlib's legend warning), so it is not drawn. A rerun with --no-plots leaves no plot of
    the earlier run beside the new metrics; without --overwrite the rerun is refused, naming the
    earlier metrics, and changes nothing."""
    gt = car_path(60, seed=0)
    write_kitti_poses(tmp_path / "gt" / "00.txt", gt)
    write_kitti_poses(tmp_path / "est" / "00.txt", noisy_estimate(gt))
    argv = ["metrics", "--gt", str(tmp_path / "gt"), "--est", str(tmp_path / "est"), "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    assert "no errors_vs_length.png" in capsys.readouterr().out
    assert sorted(p.name for p in (tmp_path / "o").glob("*.png")) == ["ate_cdf.png", "trajectory_00.png"]
    assert main(argv + ["--no-plots"]) == 2
    assert "metrics.json holds an earlier result; pass --overwrite" in capsys.readouterr().err
    assert len(list((tmp_path / "o").glob("*.png"))) == 2
    assert main(argv + ["--no-plots", "--overwrite"]) == 0
    assert "removed an earlier run's plots" in capsys.readouterr().out
    assert not list((tmp_path / "o").glob("*.png"))
