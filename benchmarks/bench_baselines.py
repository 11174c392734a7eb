"""Classical baselines on rendered KITTI-like sequences (192x640, stereo, exact poses): frames/s
and KITTI t_err / r_err and ATE for the monocular (camera-height scale: from the road's pixels, and
from a plane fitted to triangulated tracks as before) and stereo VO.
ORB-SLAM3 monocular joins the table where the ``peers`` extra (pyorbslam3) is installed; its
scale is arbitrary, so every method is also given after Sim(3) alignment (kitti-odom-eval's 7dof).

Run: .venv/bin/python benchmarks/bench_baselines.py [--frames 400]
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402

from clvo.baselines import MonoVO, StereoVO  # noqa: E402
from clvo.baselines.mono import MonoConfig  # noqa: E402
from clvo.evaluation import ate  # noqa: E402
from clvo.evaluation.kitti_devkit import SegmentErrors, mean_errors, segment_errors  # noqa: E402
from clvo.evaluation.kitti_odom_eval import evaluate as odom_eval  # noqa: E402
from clvo.io import read_kitti_calib, read_kitti_poses  # noqa: E402
from clvo.recordings.recording import image_files  # noqa: E402
from clvo.synth import SynthConfig, generate_dataset  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=400)
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp()) / "synth"
    names = ["00", "01"]
    generate_dataset(root, SynthConfig(sequences=names, frames=args.frames, height=192, width=640, stereo=True, seed=21), workers=2, progress=False)
    results = {"mono": [], "mono, ground from points": [], "stereo": []}
    times = dict.fromkeys(results, 0.0)
    n = 0
    for name in names:
        d = root / "sequences" / name
        K = read_kitti_calib(d / "calib.txt")["P2"][:, :3]
        gt = read_kitti_poses(root / "poses" / f"{name}.txt").poses
        left = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in image_files(d / "image_2")]
        right = [cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in image_files(d / "image_3")]
        n += len(left)
        t0 = time.perf_counter()
        mono, _ = MonoVO(K).run(left)
        times["mono"] += time.perf_counter() - t0
        t0 = time.perf_counter()
        points, _ = MonoVO(K, MonoConfig(ground="points")).run(left)
        times["mono, ground from points"] += time.perf_counter() - t0
        results["mono, ground from points"].append((gt, points))
        t0 = time.perf_counter()
        stereo, _ = StereoVO(K, 0.54).run(zip(left, right))
        times["stereo"] += time.perf_counter() - t0
        results["mono"].append((gt, mono))
        results["stereo"].append((gt, stereo))
    peer_fps = None
    try:
        import pyorbslam3  # noqa: F401
    except ImportError:
        print("pyorbslam3 not installed (pip install -e '.[dev,peers]'): ORB-SLAM3 left out")
    else:
        sys.path.insert(0, str(Path(__file__).parent / "peers"))
        from run_orbslam3 import run_sequence

        peer_out = root.parent / "orbslam3"
        peer_out.mkdir()
        results["ORB-SLAM3 mono"] = []
        per_frame = []
        for name in names:
            r = run_sequence(root, name, [o for o in names if o != name], peer_out)
            per_frame.append(r["mean_track_s"])
            est = read_kitti_poses(peer_out / f"{name}.txt")
            results["ORB-SLAM3 mono"].append((read_kitti_poses(root / "poses" / f"{name}.txt").poses, est))
        peer_fps = 1.0 / float(np.mean(per_frame))

    rows = []
    for method, pairs in results.items():
        if method == "ORB-SLAM3 mono":
            fps = f"{peer_fps:.1f} (fed at 10)"
            m = None
            ate_none = float("nan")
            al = [odom_eval(g, e.poses, e.frame_ids, "7dof") for g, e in pairs]
            gaps = sum(len(g) - len(e) for g, e in pairs)
        else:
            fps = f"{n / times[method]:.1f}"
            m = mean_errors(SegmentErrors.concatenate([segment_errors(g, e) for g, e in pairs]))
            ate_none = np.mean([ate(g, e, "none")[0] for g, e in pairs])
            al = [odom_eval(g, e, None, "7dof") for g, e in pairs]
            gaps = 0
        t7 = np.mean([a.t_err_pct for a in al])
        r7 = np.mean([a.r_err_deg_per_100m for a in al])
        a7 = np.mean([a.ate_m for a in al])
        rows.append([method, fps, "-" if m is None else f"{m[0] * 100:.2f}", "-" if m is None else f"{np.degrees(m[1]) * 100:.3f}",
                     "-" if not np.isfinite(ate_none) else f"{ate_none:.2f}", f"{t7:.2f}", f"{r7:.3f}", f"{a7:.2f}", str(gaps)])
    path = sum(np.linalg.norm(np.diff(g[:, :3, 3], axis=0), axis=1).sum() for g, _ in results["mono"])
    print_table(f"Baselines on {len(names)} rendered sequences x {args.frames} frames ({path:.0f} m), 192x640",
                ["method", "frames/s", "t_err %", "r_err deg/100m", "ATE m", "t_err % (Sim3)", "r_err (Sim3)", "ATE m (Sim3)", "frames without pose"], rows)


if __name__ == "__main__":
    main()
