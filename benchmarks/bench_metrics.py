"""KITTI devkit metrics on all of KITTI 00-10: clvo's vectorised evaluation against a linear-scan
implementation of the same algorithm (as the devkit and kitti-odom-eval loop) and against evo.

Run: .venv/bin/python benchmarks/bench_metrics.py   (needs ../shared/data/kitti_poses; evo optional)
"""

import sys
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).parent))
from _timing import best_of, print_table  # noqa: E402

from clvo.evaluation.kitti_devkit import LENGTHS, SegmentErrors, mean_errors, segment_errors  # noqa: E402
from clvo.io import read_kitti_poses  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "kitti_poses"


def noisy(gt: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rel = np.linalg.inv(gt[:-1]) @ gt[1:]
    noise = np.tile(np.eye(4), (len(rel), 1, 1))
    noise[:, :3, :3] = Rotation.from_rotvec(rng.normal(0, 2e-4, (len(rel), 3))).as_matrix()
    noise[:, :3, 3] = rng.normal(0, 0.02, (len(rel), 3))
    rel = rel @ noise
    out = np.empty_like(gt)
    out[0] = gt[0]
    for i, r in enumerate(rel):
        out[i + 1] = out[i] @ r
    return out


def linear_scan(gt: np.ndarray, est: np.ndarray) -> list[tuple[float, float]]:
    """The devkit's algorithm as its loops are written: a scan for each segment's last frame."""
    dist = [0.0]
    for i in range(1, len(gt)):
        dist.append(dist[-1] + float(np.linalg.norm(gt[i - 1, :3, 3] - gt[i, :3, 3])))
    errs = []
    for first in range(0, len(gt), 10):
        for L in LENGTHS:
            last = -1
            for i in range(first, len(dist)):
                if dist[i] > dist[first] + L:
                    last = i
                    break
            if last == -1:
                continue
            E = np.linalg.inv(np.linalg.inv(est[first]) @ est[last]) @ (np.linalg.inv(gt[first]) @ gt[last])
            r = np.arccos(max(min(0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0), 1.0), -1.0))
            errs.append((float(np.linalg.norm(E[:3, 3])) / L, r / L))
    return errs


def main():
    if not DATA.exists():
        print(f"skipped: {DATA} is absent")
        return
    seqs = [f"{i:02d}" for i in range(11)]
    gts = {s: read_kitti_poses(DATA / f"{s}.txt").poses for s in seqs}
    ests = {s: noisy(g, int(s)) for s, g in gts.items()}
    frames = sum(len(g) for g in gts.values())

    def clvo_all():
        return mean_errors(SegmentErrors.concatenate([segment_errors(gts[s], ests[s]) for s in seqs]))

    def clvo_all64():
        return mean_errors(SegmentErrors.concatenate([segment_errors(gts[s], ests[s], precision="float64") for s in seqs]))

    def scan_all():
        errs = [e for s in seqs for e in linear_scan(gts[s], ests[s])]
        return float(np.mean([e[0] for e in errs])), float(np.mean([e[1] for e in errs]))

    from clvo.evaluation.report import evaluate_sequences
    from clvo.evaluation.sequences import SequencePair
    from clvo.io import Trajectory

    pairs = [SequencePair(s, Trajectory(gts[s]), Trajectory(ests[s])) for s in seqs]

    def clvo_report():
        return evaluate_sequences(pairs)

    rows = []
    t_clvo = best_of(clvo_all, repeat=7)
    t_report = best_of(clvo_report, repeat=3)
    t_clvo64 = best_of(clvo_all64, repeat=7)
    t_scan = best_of(scan_all, repeat=1, warmup=0)
    m, m_scan = clvo_all64(), scan_all()
    assert abs(m[0] - m_scan[0]) < 1e-9 * m[0], (m, m_scan)
    rows.append(["clvo devkit metrics, float32 (default)", f"{t_clvo:.3f}", "1.0"])
    rows.append(["clvo devkit metrics, float64", f"{t_clvo64:.3f}", f"{t_clvo64 / t_clvo:.1f}"])
    rows.append(["clvo full report (segments, per-length, ATE x3, RPE)", f"{t_report:.3f}", f"{t_report / t_clvo:.1f}"])
    rows.append(["linear-scan loops (devkit / kitti-odom-eval style)", f"{t_scan:.3f}", f"{t_scan / t_clvo:.0f}"])

    try:
        from evo.core import filters, metrics
        from evo.core.trajectory import PosePath3D
    except ImportError:
        rows.append(["evo_ape + evo_rpe (not installed)", "-", "-"])
    else:
        paths = {s: (PosePath3D(poses_se3=list(gts[s])), PosePath3D(poses_se3=list(ests[s]))) for s in seqs}

        def evo_all():
            for ref, est in paths.values():
                ape = metrics.APE(metrics.PoseRelation.translation_part)
                ape.process_data((ref, est))
                for L in LENGTHS:
                    rpe = metrics.RPE(metrics.PoseRelation.translation_part, delta=L, delta_unit=metrics.Unit.meters, all_pairs=True)
                    try:
                        rpe.process_data((ref, est))
                    except filters.FilterException:  # sequence shorter than L
                        pass

        t_evo = best_of(evo_all, repeat=1, warmup=0)
        rows.append(["evo APE + RPE over 100..800 m (in-process API)", f"{t_evo:.3f}", f"{t_evo / t_clvo:.0f}"])

    print_table(
        f"KITTI 00-10 ground truth ({frames} poses) against seeded noisy estimates; best wall-clock seconds",
        ["implementation", "seconds", "x clvo"],
        rows,
    )
    print(f"\nclvo pooled t_err {m[0] * 100:.4f} %, r_err {np.degrees(m[1]):.6f} deg/m; linear scan agrees to 1e-9")


if __name__ == "__main__":
    main()
