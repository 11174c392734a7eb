"""Pairing ground-truth and estimated trajectory files into named sequences."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import FormatError, Trajectory, read_trajectory
from .association import associate


@dataclass
class SequencePair:
    name: str
    gt: Trajectory
    est: Trajectory
    note: str | None = None


def find_pairs(gt: str | Path, est: str | Path, seqs: list[str] | None = None, gt_format: str = "kitti",
               est_format: str = "kitti") -> list[tuple[str, Path, Path]]:
    """(name, gt file, est file) for each sequence. GT and EST are each a file or a folder of ``NN.txt``.

    With folders and no ``seqs``, the sequences are the estimate's files. A sequence missing on
    either side is an error naming both paths.
    """
    gt, est = Path(gt), Path(est)
    for p in (gt, est):
        if not p.exists():
            raise FormatError(p, None, "no such file or folder")
    if est.is_file() and gt.is_file():
        if seqs and len(seqs) > 1:
            raise ValueError(f"--seqs names {len(seqs)} sequences, but --gt and --est are single files; give folders of NN.txt, or one name")
        return [(seqs[0] if seqs else est.stem, gt, est)]
    if est.is_file() != gt.is_file():
        raise FormatError(est, None, f"compare a file with a file or a folder with a folder, not with {gt}")
    ext = {"euroc": ".csv"}
    if seqs is None:
        suffix = ext.get(est_format, ".txt")
        seqs = sorted(p.stem for p in est.glob(f"*{suffix}"))
        if not seqs:
            raise FormatError(est, None, f"holds no *{suffix} trajectory files")
    out = []
    for s in seqs:
        g, e = gt / f"{s}{ext.get(gt_format, '.txt')}", est / f"{s}{ext.get(est_format, '.txt')}"
        missing = [str(p) for p in (g, e) if not p.is_file()]
        if missing:
            have = sorted(p.stem for p in est.glob(f"*{ext.get(est_format, '.txt')}"))
            hint = f"; did you mean {int(s):02d}?" if s.isdigit() and f"{int(s):02d}" in have and f"{int(s):02d}" != s else ""
            raise FormatError(missing[0], None, f"sequence {s}: missing (ground truth {g}, estimate {e}){hint} "
                              f"(the estimate folder holds {' '.join(have[:12]) or 'no trajectory files'}{' ...' if len(have) > 12 else ''})")
        out.append((s, g, e))
    return out


def load_pair(name: str, gt_path: Path, est_path: Path, gt_format: str, est_format: str, protocol: str, max_diff: float = 0.01) -> SequencePair:
    """Read both files and put them frame by frame: by time stamps (TUM/EuRoC) or by frame index (KITTI)."""
    gt = read_trajectory(gt_path, gt_format)
    est = read_trajectory(est_path, est_format)
    if gt.stamps is not None and est.stamps is not None:
        n_est = len(est)
        gt, est = associate(gt, est, max_diff=max_diff)
        return SequencePair(name, gt, est, note=f"associated {len(est)} of {n_est} estimated poses by time stamp (max diff {max_diff} s)")
    if est.frame_ids is not None and protocol == "devkit":
        if not np.array_equal(est.frame_ids, np.arange(len(gt))):
            raise FormatError(est_path, None,
                              f"frame indices have gaps or do not cover the {len(gt)} frames of {gt_path}: "
                              "the devkit protocol compares frame by frame (use --protocol kitti-odom-eval)")
        est = Trajectory(est.poses, path=est.path)
    if protocol == "devkit" and len(gt) != len(est):
        raise FormatError(est_path, None, f"holds {len(est)} poses but the ground truth {gt_path} holds {len(gt)}")
    return SequencePair(name, gt, est)
