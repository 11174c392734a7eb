"""KITTI devkit segment errors: against a slow loop-form reference and against compiled C++."""

import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from clvo.evaluation.kitti_devkit import (
    LENGTHS,
    errors_by_length,
    last_frames,
    mean_errors,
    segment_errors,
    trajectory_distances,
)
from clvo.io import read_kitti_poses, write_kitti_poses

from .conftest import shared
from .helpers import car_path, noisy_estimate

F32 = np.float32


def slow_devkit(gt, est):
    """The devkit's loops, one scalar at a time, with the devkit's float/double types."""
    dist = [F32(0.0)]
    for i in range(1, len(gt)):
        dx, dy, dz = (F32(gt[i - 1][k, 3] - gt[i][k, 3]) for k in range(3))
        dist.append(F32(dist[i - 1] + np.sqrt(F32(F32(F32(dx * dx) + F32(dy * dy)) + F32(dz * dz)))))
    out = []
    for first in range(0, len(gt), 10):
        for L in LENGTHS:
            L = F32(L)
            last = -1
            for i in range(first, len(dist)):
                if dist[i] > F32(dist[first] + L):
                    last = i
                    break
            if last == -1:
                continue
            dg = np.linalg.inv(gt[first]) @ gt[last]
            de = np.linalg.inv(est[first]) @ est[last]
            E = np.linalg.inv(de) @ dg
            a, b, c = F32(E[0, 0]), F32(E[1, 1]), F32(E[2, 2])
            d = F32(0.5 * (float(F32(F32(a + b) + c)) - 1.0))
            r = F32(math.acos(float(max(min(d, F32(1.0)), F32(-1.0)))))
            tx, ty, tz = F32(E[0, 3]), F32(E[1, 3]), F32(E[2, 3])
            t = np.sqrt(F32(F32(F32(tx * tx) + F32(ty * ty)) + F32(tz * tz)))
            out.append((first, last, L, F32(r / L), F32(t / L)))
    return out


def check_against_slow(gt, est):
    seg = segment_errors(gt, est)
    ref = slow_devkit(gt, est)
    assert len(seg) == len(ref)
    assert seg.first_frame.tolist() == [r[0] for r in ref]
    assert seg.last_frame.tolist() == [r[1] for r in ref]
    np.testing.assert_array_equal(seg.r_err, np.array([r[3] for r in ref], F32))
    np.testing.assert_array_equal(seg.t_err, np.array([r[4] for r in ref], F32))
    return seg


def test_matches_slow_reference_on_synthetic_drive_with_a_stop():
    gt = car_path(900, seed=3, speed=1.3, stop=(200, 260))
    est = noisy_estimate(gt, seed=4)
    seg = check_against_slow(gt, est)
    assert len(seg) > 100
    assert seg.t_err.dtype == np.float32


def test_matches_slow_reference_on_real_kitti_09():
    gt = read_kitti_poses(shared("kitti_poses", "09.txt")).poses
    est = read_kitti_poses(shared("results", "kitti_odom_eval_example_1", "09.txt")).poses
    check_against_slow(gt[:700], est[:700])


def test_last_frame_is_first_strictly_beyond_start_plus_length():
    dist = np.array([0, 50, 100, 100, 150, 200, 250], dtype=F32)
    last = last_frames(dist, np.array([0, 1, 2]), np.array([100.0, 150.0]))
    # From 0: > 100 first at 4 (150), > 150 at 5. From 1: > 150 -> 5, > 200 -> 6. From 2: > 200 -> 6, > 250 none.
    assert last.tolist() == [[4, 5], [5, 6], [6, -1]]
    assert last_frames(dist, np.array([3]), np.array([100.0])).tolist() == [[6]]
    assert last_frames(dist, np.array([4]), np.array([100.0])).tolist() == [[-1]]  # 250 is not > 150 + 100


def test_perfect_estimate_has_zero_error_and_identical_float64_mode():
    gt = car_path(400, seed=1)
    for precision in ("float32", "float64"):
        seg = segment_errors(gt, gt.copy(), precision=precision)
        assert len(seg) > 0
        assert np.all(seg.t_err < 1e-6) and np.all(seg.r_err < 1e-5)


def test_float64_mode_is_close_to_float32_mode():
    gt = car_path(800, seed=2, speed=1.5)
    est = noisy_estimate(gt, seed=5)
    m32 = mean_errors(segment_errors(gt, est, precision="float32"))
    m64 = mean_errors(segment_errors(gt, est, precision="float64"))
    assert m32[0] == pytest.approx(m64[0], rel=1e-4)
    assert m32[1] == pytest.approx(m64[1], rel=2e-2)  # acos near 1 in float32 is coarse, as in the devkit


def test_short_sequence_has_no_segment_not_zero():
    gt = car_path(80, seed=0, speed=1.0)  # 79 m of path
    seg = segment_errors(gt, noisy_estimate(gt))
    assert len(seg) == 0
    assert mean_errors(seg) is None
    assert all(row["t_err"] is None for row in errors_by_length(seg))


def test_count_mismatch_is_an_error():
    gt = car_path(200)
    with pytest.raises(ValueError, match="frame by frame"):
        segment_errors(gt, gt[:-1])


def test_distances_accumulate_in_float32_order():
    gt = car_path(300, seed=7, speed=0.77)
    d = trajectory_distances(gt)
    assert d.dtype == np.float32 and d[0] == 0
    assert d[-1] == pytest.approx(0.77 * 299, rel=1e-3)


@pytest.fixture(scope="module")
def devkit_binary(tmp_path_factory):
    cxx = shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        pytest.skip("no C++ compiler: cannot build the C++ devkit re-statement")
    exe = tmp_path_factory.mktemp("devkit") / "devkit_segments"
    src = Path(__file__).parent / "reference" / "devkit_segments.cpp"
    subprocess.run([cxx, "-O2", "-o", str(exe), str(src)], check=True)
    return exe


def run_cpp(exe, pairs):
    out = subprocess.run([str(exe)] + [str(p) for pair in pairs for p in pair], check=True, capture_output=True, text=True).stdout
    lines = out.strip().splitlines()
    segs = np.array([[float(v) for v in l.split()] for l in lines[:-1]])
    stats = [float(v) for v in lines[-1].split()[1:]]
    return segs, stats


def test_pooled_stats_equal_compiled_cpp_on_kitti_09_10(devkit_binary):
    """The pooled mean over all segments of both sequences is what the devkit writes to stats.txt."""
    pairs, segs = [], []
    for s in ("09", "10"):
        g, e = shared("kitti_poses", f"{s}.txt"), shared("results", "kitti_odom_eval_example_1", f"{s}.txt")
        pairs.append((g, e))
        segs.append(segment_errors(read_kitti_poses(g).poses, read_kitti_poses(e).poses))
    cpp_segs, cpp_stats = run_cpp(devkit_binary, pairs)
    r = np.concatenate([s.r_err for s in segs])
    t = np.concatenate([s.t_err for s in segs])
    np.testing.assert_array_equal(r, cpp_segs[:, 1].astype(F32))
    np.testing.assert_array_equal(t, cpp_segs[:, 2].astype(F32))
    from clvo.evaluation.kitti_devkit import SegmentErrors

    t_mean, r_mean = mean_errors(SegmentErrors.concatenate(segs))
    assert t_mean == pytest.approx(cpp_stats[0], rel=1e-6)
    assert r_mean == pytest.approx(cpp_stats[1], rel=1e-6)


def test_synthetic_files_equal_compiled_cpp(devkit_binary, tmp_path):
    gt = car_path(1200, seed=11, speed=1.1, stop=(500, 540))
    est = noisy_estimate(gt, seed=12, scale=1.03)
    write_kitti_poses(tmp_path / "gt.txt", gt, fmt="%.6e")
    write_kitti_poses(tmp_path / "est.txt", est, fmt="%.6e")
    g, e = read_kitti_poses(tmp_path / "gt.txt").poses, read_kitti_poses(tmp_path / "est.txt").poses
    seg = segment_errors(g, e)
    cpp_segs, cpp_stats = run_cpp(devkit_binary, [(tmp_path / "gt.txt", tmp_path / "est.txt")])
    assert seg.first_frame.tolist() == cpp_segs[:, 0].astype(int).tolist()
    np.testing.assert_array_equal(seg.t_err, cpp_segs[:, 2].astype(F32))
    np.testing.assert_array_equal(seg.speed, cpp_segs[:, 4].astype(F32))
    assert mean_errors(seg)[0] == pytest.approx(cpp_stats[0], rel=1e-6)
