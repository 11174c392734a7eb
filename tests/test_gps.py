"""Comparison with GPS for data without ground truth (the paper's Malaga experiment)."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.cli.main import main
from clvo.evaluation.gps import compare_with_gps
from clvo.geometry.geodetic import geodetic_to_enu
from clvo.io import write_kitti_poses, write_kitti_times

from .helpers import car_path


def test_enu_of_small_steps_matches_the_earth_radii_by_hand():
    a, e2 = 6378137.0, 6.69437999014e-3
    lat = np.radians(36.72)
    meridian = a * (1 - e2) / (1 - e2 * np.sin(lat) ** 2) ** 1.5
    normal = a / np.sqrt(1 - e2 * np.sin(lat) ** 2)
    d = 1e-4  # degrees
    enu = geodetic_to_enu([36.72, 36.72 + d, 36.72], [-4.42, -4.42, -4.42 + d], [50.0, 50.0, 53.0])
    np.testing.assert_allclose(enu[1], [0, meridian * np.radians(d), 0], atol=2e-3)
    np.testing.assert_allclose(enu[2], [normal * np.cos(lat) * np.radians(d), 0, 3.0], atol=2e-3)


def test_sim3_alignment_recovers_a_scaled_rotated_estimate():
    gt = car_path(300, seed=3)
    stamps = 0.1 * np.arange(300)
    gps = np.column_stack([stamps[::10], gt[::10, 0, 3], gt[::10, 2, 3], -gt[::10, 1, 3]])  # 1 Hz fixes, east-north-up
    R = Rotation.from_euler("xyz", [0.3, -1.0, 0.2]).as_matrix()
    est = 0.5 * gt[:, :3, 3] @ R.T + [5, -2, 1]
    cmp = compare_with_gps(est, stamps, gps, "7dof")
    assert cmp.scale == pytest.approx(2.0, rel=1e-3)
    assert cmp.summary()["rmse_m"] < 0.05  # only the linear interpolation between fixes remains
    assert compare_with_gps(est, stamps, gps, "6dof").summary()["rmse_m"] > 5  # no scale, far off
    with pytest.raises(ValueError, match="one clock"):
        compare_with_gps(est, stamps + 1e4, gps)


def test_metrics_gps_command_labels_and_writes(tmp_path, capsys):
    gt = car_path(200, seed=4)
    stamps = 0.1 * np.arange(200)
    np.savetxt(tmp_path / "gps.txt", np.column_stack([stamps[::5], gt[::5, 0, 3], gt[::5, 2, 3], np.zeros(40)]))
    write_kitti_poses(tmp_path / "est" / "05.txt", gt)
    write_kitti_times(tmp_path / "times.txt", stamps)
    args = ["metrics", "--gps", str(tmp_path / "gps.txt"), "--est", str(tmp_path / "est" / "05.txt")]
    assert main(args) == 2
    assert "--times" in capsys.readouterr().err
    assert main(args + ["--times", str(tmp_path / "times.txt"), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "compared with GPS" in out and "not ground truth" in out
    res = json.loads((tmp_path / "o" / "gps_metrics.json").read_text())["05"]
    assert res["compared_with"] == "GPS (not ground truth)" and res["positions"] == 196 and res["rmse_m"] < 0.05
    assert (tmp_path / "o" / "gps_05.png").read_bytes()[:4] == b"\x89PNG"


def test_metrics_without_gt_or_gps_says_what_to_give(tmp_path, capsys):
    (tmp_path / "e.txt").write_text("1 0 0 0 0 1 0 0 0 0 1 0\n")
    assert main(["metrics", "--est", str(tmp_path / "e.txt")]) == 2
    assert "--gt" in capsys.readouterr().err
