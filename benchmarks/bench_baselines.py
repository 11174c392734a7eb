"""Classical baselines on rendered KITTI-like sequences (192x640, stereo, exact poses): frames/s
and KITTI t_err / r_err and ATE for the monocular (camera-height scale) and stereo VO.
ORB-SLAM3 runs separately through its own package (not included yet).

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
from clvo.data.kitti import image_files  # noqa: E402
from clvo.data.synthetic import SynthConfig, generate_dataset  # noqa: E402
from clvo.evaluation import ate  # noqa: E402
from clvo.evaluation.kitti_devkit import SegmentErrors, mean_errors, segment_errors  # noqa: E402
from clvo.io import read_kitti_calib, read_kitti_poses  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=400)
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp()) / "synth"
    names = ["00", "01"]
    generate_dataset(root, SynthConfig(sequences=names, frames=args.frames, height=192, width=640, stereo=True, seed=21), workers=2, progress=False)
    results = {"mono": [], "stereo": []}
    times = {"mono": 0.0, "stereo": 0.0}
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
        stereo, _ = StereoVO(K, 0.54).run(zip(left, right))
        times["stereo"] += time.perf_counter() - t0
        results["mono"].append((gt, mono))
        results["stereo"].append((gt, stereo))
    rows = []
    for method, pairs in results.items():
        m = mean_errors(SegmentErrors.concatenate([segment_errors(g, e) for g, e in pairs]))
        ate_none = np.mean([ate(g, e, "none")[0] for g, e in pairs])
        ate_sim3 = np.mean([ate(g, e, "sim3")[0] for g, e in pairs])
        rows.append([method, f"{n / times[method]:.1f}", "-" if m is None else f"{m[0] * 100:.2f}", "-" if m is None else f"{np.degrees(m[1]) * 100:.3f}", f"{ate_none:.2f}", f"{ate_sim3:.2f}"])
    path = sum(np.linalg.norm(np.diff(g[:, :3, 3], axis=0), axis=1).sum() for g, _ in results["mono"])
    print_table(f"Baselines on {len(names)} rendered sequences x {args.frames} frames ({path:.0f} m), 192x640, no alignment for t_err/r_err",
                ["method", "frames/s", "t_err (%)", "r_err (deg/100m)", "ATE (m)", "ATE Sim(3) (m)"], rows)


if __name__ == "__main__":
    main()
