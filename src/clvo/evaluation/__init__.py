"""Trajectory evaluation in numpy: KITTI devkit segment errors (exact), the kitti-odom-eval protocol,
ATE with Umeyama alignment, RPE, CDFs, reports and plots. Nothing here imports torch."""

from .absolute import ate, cdf, position_errors
from .align import ALIGNMENTS, align_trajectory, umeyama
from .kitti_devkit import LENGTHS, SegmentErrors, mean_errors, segment_errors, trajectory_distances
from .relative import distance_pairs, frame_pairs, rpe
from .report import evaluate_sequences, format_table, write_report

__all__ = [
    "ALIGNMENTS",
    "LENGTHS",
    "SegmentErrors",
    "align_trajectory",
    "ate",
    "cdf",
    "distance_pairs",
    "evaluate_sequences",
    "format_table",
    "frame_pairs",
    "mean_errors",
    "position_errors",
    "rpe",
    "segment_errors",
    "trajectory_distances",
    "umeyama",
    "write_report",
]
