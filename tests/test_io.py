"""Readers and writers, and one clear message (file and line) for each kind of bad input."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from clvo.io import (
    FormatError,
    Trajectory,
    check_pose_count,
    read_euroc_csv,
    read_kitti_calib,
    read_kitti_poses,
    read_kitti_times,
    read_trajectory,
    read_tum,
    write_kitti_poses,
    write_kitti_times,
    write_trajectory,
    write_tum,
)

from .conftest import shared


def random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=seed).as_matrix()
    T[:, :3, 3] = rng.normal(size=(n, 3)) * 100
    return T


def kitti_line(T):
    return " ".join(f"{v:.6e}" for v in T[:3, :4].ravel())


@pytest.fixture
def good_lines():
    return [kitti_line(T) for T in random_poses(5)]


def write(tmp_path, name, lines):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_kitti_round_trip_is_bit_exact(tmp_path):
    T = random_poses(50)
    write_kitti_poses(tmp_path / "a.txt", T)
    back = read_kitti_poses(tmp_path / "a.txt")
    assert np.array_equal(back.poses, T)
    assert back.frame_ids is None


def test_kitti_13_column_variant_keeps_frame_ids(tmp_path):
    T = random_poses(4)
    write_kitti_poses(tmp_path / "a.txt", T, frame_ids=np.array([2, 3, 7, 9]))
    back = read_kitti_poses(tmp_path / "a.txt")
    assert back.frame_ids.tolist() == [2, 3, 7, 9]
    assert np.array_equal(back.poses, T)


def test_reads_shared_kitti_files():
    gt = read_kitti_poses(shared("kitti_poses", "09.txt"))
    assert len(gt) == 1591
    np.testing.assert_allclose(gt.poses[0], np.eye(4), atol=1e-9)
    ex0 = read_kitti_poses(shared("results", "kitti_odom_eval_example_0", "09.txt"))
    assert ex0.frame_ids[0] == 2 and len(ex0) == 1589 and ex0.frame_ids[-1] == 1590


@pytest.mark.parametrize(
    "mutate, line, message",
    [
        (lambda ls: ls.__setitem__(2, ls[2] + " 1.0 2.0"), 3, "expected 12 or 13 numbers, found 14"),
        (lambda ls: ls.__setitem__(3, " ".join(ls[3].split()[:11])), 4, "found 11"),
        (lambda ls: ls.__setitem__(1, ls[1].replace(ls[1].split()[4], "abc", 1)), 2, "'abc' is not a number"),
        (lambda ls: ls.__setitem__(4, ls[4].replace(ls[4].split()[3], "nan", 1)), 5, "'nan' is not finite"),
        (lambda ls: ls.__setitem__(0, ls[0].replace(ls[0].split()[7], "inf", 1)), 1, "'inf' is not finite"),
        (lambda ls: ls.__setitem__(2, "0 " + ls[2]), 3, "13 columns, but earlier lines have 12"),
    ],
)
def test_kitti_bad_lines_name_file_and_line(tmp_path, good_lines, mutate, line, message):
    mutate(good_lines)
    p = write(tmp_path, "bad.txt", good_lines)
    with pytest.raises(FormatError, match=message) as info:
        read_kitti_poses(p)
    assert info.value.line == line
    assert str(info.value).startswith(f"{p}:{line}: ")


def test_kitti_non_rotation_and_reflection(tmp_path, good_lines):
    T = np.eye(4)
    T[0, 0] = 1.01
    lines = good_lines[:2] + [kitti_line(T)]
    with pytest.raises(FormatError, match=r"not a rotation: max \|R\^T R - I\|") as info:
        read_kitti_poses(write(tmp_path, "a.txt", lines))
    assert info.value.line == 3
    T = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(FormatError, match=r"det\(R\)") as info:
        read_kitti_poses(write(tmp_path, "b.txt", [kitti_line(T)] + good_lines))
    assert info.value.line == 1


def test_kitti_rotation_tolerance_accepts_printed_precision(tmp_path):
    T = random_poses(3)
    T[:, :3, :3] *= 1 + 2e-4  # |R^T R - I| = 4e-4, within the 1e-3 tolerance
    read_kitti_poses(write(tmp_path, "a.txt", [kitti_line(x) for x in T]))


def test_kitti_frame_index_must_be_integer_and_increasing(tmp_path, good_lines):
    with pytest.raises(FormatError, match="not a non-negative integer") as info:
        read_kitti_poses(write(tmp_path, "a.txt", ["0 " + good_lines[0], "1.5 " + good_lines[1]]))
    assert info.value.line == 2
    with pytest.raises(FormatError, match="increase strictly") as info:
        read_kitti_poses(write(tmp_path, "b.txt", ["3 " + good_lines[0], "3 " + good_lines[1]]))
    assert info.value.line == 2


def test_missing_and_empty_files(tmp_path):
    with pytest.raises(FormatError, match="no such file"):
        read_kitti_poses(tmp_path / "nope.txt")
    (tmp_path / "empty.txt").write_text("\n\n")
    with pytest.raises(FormatError, match="no data lines"):
        read_kitti_poses(tmp_path / "empty.txt")


def test_blank_lines_are_skipped_and_line_numbers_stay_true(tmp_path, good_lines):
    lines = [good_lines[0], "", good_lines[1], "", "1 2 3"]
    with pytest.raises(FormatError) as info:
        read_kitti_poses(write(tmp_path, "a.txt", lines))
    assert info.value.line == 5


def test_pose_count_mismatch_names_both():
    with pytest.raises(FormatError, match="holds 10 poses but seq/image_2 holds 11 images") as info:
        check_pose_count("poses/00.txt", 10, "seq/image_2", 11)
    assert "poses/00.txt" in str(info.value)
    check_pose_count("a", 3, "b", 3)


def test_calib_labelled_and_unlabelled(tmp_path):
    real = read_kitti_calib(shared("kitti_mini", "sequences", "06", "calib.txt"))
    assert set(real) >= {"P0", "P1", "P2", "P3"}
    assert real["P0"][0, 0] == pytest.approx(707.0912)
    assert real["P1"][0, 3] == pytest.approx(-379.8145)
    rows = [" ".join(str(float(i * 12 + j)) for j in range(12)) for i in range(4)]
    cal = read_kitti_calib(write(tmp_path, "calib.txt", rows))
    assert list(cal) == ["P0", "P1", "P2", "P3"]
    assert cal["P2"][1, 2] == 30.0
    with pytest.raises(FormatError, match="P1: expected 12 numbers, found 11") as info:
        read_kitti_calib(write(tmp_path, "bad.txt", ["P0: " + rows[0], "P1: " + rows[1].rsplit(" ", 1)[0]]))
    assert info.value.line == 2
    with pytest.raises(FormatError, match="'x' is not a number"):
        read_kitti_calib(write(tmp_path, "bad2.txt", ["P0: " + rows[0].replace("5.0", "x")]))


def test_times(tmp_path):
    t = read_kitti_times(shared("kitti_mini", "sequences", "06", "times.txt"))
    assert len(t) == 51 and t[0] == 0.0 and t[1] == pytest.approx(0.1044989)
    write_kitti_times(tmp_path / "t.txt", np.arange(5) * 0.1)
    np.testing.assert_allclose(read_kitti_times(tmp_path / "t.txt"), np.arange(5) * 0.1)
    with pytest.raises(FormatError, match="must not decrease") as info:
        read_kitti_times(write(tmp_path, "bad.txt", ["0.0", "0.2", "0.1"]))
    assert info.value.line == 3
    with pytest.raises(FormatError, match="expected 1 numbers, found 2"):
        read_kitti_times(write(tmp_path, "bad2.txt", ["0.0", "0.1 0.2"]))


def test_tum_round_trip_and_real_file(tmp_path):
    T = random_poses(20)
    stamps = 1305031102.0 + np.arange(20) * 0.033
    write_tum(tmp_path / "a.txt", T, stamps)
    back = read_tum(tmp_path / "a.txt")
    np.testing.assert_allclose(back.poses, T, atol=1e-12)
    np.testing.assert_allclose(back.stamps, stamps, rtol=0, atol=1e-9)
    gt = read_tum(shared("tum_euroc", "freiburg1_xyz-groundtruth.txt"))
    assert len(gt) > 1000 and gt.stamps[0] > 1.3e9


def test_tum_bad_quaternion_and_stamps(tmp_path):
    with pytest.raises(FormatError, match="quaternion norm") as info:
        read_tum(write(tmp_path, "a.txt", ["# c", "1.0 0 0 0 0 0 0 1", "2.0 0 0 0 0 0 0.5 0.5"]))
    assert info.value.line == 3
    with pytest.raises(FormatError, match="must not decrease") as info:
        read_tum(write(tmp_path, "b.txt", ["1.0 0 0 0 0 0 0 1", "1.0 0 0 0 0 0 0 1", "0.9 0 0 0 0 0 0 1"]))
    assert info.value.line == 3  # a repeated stamp (as in real EuRoC exports) is accepted
    with pytest.raises(FormatError, match="expected 8 numbers, found 7"):
        read_tum(write(tmp_path, "c.txt", ["1.0 0 0 0 0 0 1"]))


def test_euroc_csv(tmp_path):
    gt = read_euroc_csv(shared("tum_euroc", "V102_groundtruth.csv"))
    assert gt.stamps[0] == pytest.approx(1403715524.907143168)
    # First row: p = (0.515356, 1.996773, 0.971104), q_wxyz = (0.161996, 0.789985, -0.205376, 0.554528).
    np.testing.assert_allclose(gt.positions[0], [0.515356, 1.996773, 0.971104])
    q = np.array([0.789985, -0.205376, 0.554528, 0.161996])
    np.testing.assert_allclose(gt.poses[0, :3, :3], Rotation.from_quat(q).as_matrix(), atol=1e-12)
    with pytest.raises(FormatError, match="'x' is not a number") as info:
        read_euroc_csv(write(tmp_path, "a.csv", ["#timestamp,...", "1,0,0,0,1,0,0,0", "2,0,0,x,1,0,0,0"]))
    assert info.value.line == 3
    with pytest.raises(FormatError, match="at least 8"):
        read_euroc_csv(write(tmp_path, "b.csv", ["1,0,0,0,1,0,0"]))


def test_dispatch_and_trajectory_writer(tmp_path):
    traj = Trajectory(random_poses(3), stamps=np.array([0.0, 0.1, 0.2]))
    write_trajectory(tmp_path / "a.txt", traj, "tum")
    np.testing.assert_allclose(read_trajectory(tmp_path / "a.txt", "tum").poses, traj.poses, atol=1e-12)
    write_trajectory(tmp_path / "b.txt", traj, "kitti")
    assert np.array_equal(read_trajectory(tmp_path / "b.txt", "kitti").poses, traj.poses)
    with pytest.raises(ValueError, match="format must be one of"):
        read_trajectory(tmp_path / "a.txt", "csv")
