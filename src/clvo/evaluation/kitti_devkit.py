"""The KITTI odometry devkit's segment errors (``evaluate_odometry.cpp``), vectorised.

For every 10th frame and every length L in 100..800 m, the segment ends at the first frame whose
ground-truth path distance exceeds start + L (strictly); its error is the pose
inv(inv(E_first) E_last) @ inv(G_first) G_last, as rotation angle and translation norm over L.
``precision="float32"`` reproduces the devkit's arithmetic: poses and matrix products in double,
distances, errors, their ratios and sums in float, so results agree with the C++ tool to its
printed digits. ``precision="float64"`` keeps everything in double.
"""

from dataclasses import dataclass

import numpy as np

LENGTHS = (100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0)
STEP = 10


@dataclass
class SegmentErrors:
    """One entry per segment, in the devkit's order (by first frame, then by length)."""

    first_frame: np.ndarray
    last_frame: np.ndarray
    length: np.ndarray
    r_err: np.ndarray  # rad per metre
    t_err: np.ndarray  # metres per metre
    speed: np.ndarray  # m/s, at the devkit's assumed 10 Hz

    def __len__(self) -> int:
        return len(self.first_frame)

    @staticmethod
    def concatenate(parts: list["SegmentErrors"]) -> "SegmentErrors":
        fields = SegmentErrors.__dataclass_fields__
        return SegmentErrors(**{f: np.concatenate([getattr(p, f) for p in parts]) for f in fields})


def trajectory_distances(poses: np.ndarray, precision: str = "float32") -> np.ndarray:
    """Cumulative path length along (N, 4, 4) poses, accumulated in order as the devkit does."""
    ft = _dtype(precision)
    d = (poses[:-1, :3, 3] - poses[1:, :3, 3]).astype(ft)
    step = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    return np.concatenate([np.zeros(1, ft), np.cumsum(step, dtype=ft)])


def last_frames(dist: np.ndarray, first: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(F, L) index of the first frame with dist > dist[first] + L, or -1 (binary search)."""
    ft = dist.dtype
    threshold = dist[first][:, None] + lengths.astype(ft)[None, :]
    last = np.searchsorted(dist, threshold, side="right")
    return np.where(last < len(dist), last, -1)


def has_segments(poses: np.ndarray, lengths=LENGTHS, precision: str = "float32") -> bool:
    """Whether ground-truth (N, 4, 4) poses hold a devkit segment at all: the path from the first
    frame, the longest from any, passes the shortest length. It depends on the ground truth alone,
    so a sequence without one need not be predicted to be scored (it would add no segment)."""
    dist = trajectory_distances(poses, precision)
    return bool(last_frames(dist, np.zeros(1, int), np.array([min(lengths)], np.float64))[0, 0] >= 0)


def rotation_error(E: np.ndarray, precision: str = "float32") -> np.ndarray:
    """acos(clamp((trace - 1) / 2)) of (M, 4, 4) error poses, with the devkit's float/double mix."""
    ft = _dtype(precision)
    a, b, c = (E[:, i, i].astype(ft) for i in range(3))
    d = (0.5 * (((a + b) + c).astype(np.float64) - 1.0)).astype(ft)
    # numpy's SIMD float32 arccos is off by an ulp for a third of inputs; the double acos rounded
    # to float equals C's acosf, which the devkit calls.
    return np.arccos(np.clip(d, ft(-1.0), ft(1.0)).astype(np.float64)).astype(ft)


def translation_error(E: np.ndarray, precision: str = "float32") -> np.ndarray:
    ft = _dtype(precision)
    dx, dy, dz = (E[:, i, 3].astype(ft) for i in range(3))
    return np.sqrt(dx * dx + dy * dy + dz * dz)


def segment_errors(
    gt: np.ndarray,
    est: np.ndarray,
    lengths=LENGTHS,
    step: int = STEP,
    precision: str = "float32",
    dist: np.ndarray | None = None,
) -> SegmentErrors:
    """Segment errors of estimated against ground-truth (N, 4, 4) poses, frame by frame."""
    if len(gt) != len(est):
        raise ValueError(f"ground truth has {len(gt)} poses, estimate {len(est)}: the devkit compares frame by frame")
    ft = _dtype(precision)
    lengths = np.asarray(lengths, dtype=np.float64)
    if dist is None:
        dist = trajectory_distances(gt, precision)
    first = np.arange(0, len(gt), step)
    last = last_frames(dist, first, lengths)
    fi, li = np.nonzero(last >= 0)
    f, l, L = first[fi], last[fi, li], lengths[li]
    delta_gt = np.linalg.inv(gt[f]) @ gt[l]
    delta_est = np.linalg.inv(est[f]) @ est[l]
    E = np.linalg.inv(delta_est) @ delta_gt
    Lf = L.astype(ft)
    num_frames = (l - f + 1).astype(ft)
    speed = (Lf.astype(np.float64) / (0.1 * num_frames.astype(np.float64))).astype(ft)
    return SegmentErrors(
        first_frame=f,
        last_frame=l,
        length=Lf,
        r_err=rotation_error(E, precision) / Lf,
        t_err=translation_error(E, precision) / Lf,
        speed=speed,
    )


def mean_errors(seg: SegmentErrors) -> tuple[float, float] | None:
    """(t_err, r_err) averaged over segments as the devkit's stats.txt: running sums, then / count.

    None where there is no segment (a sequence shorter than the shortest length).
    """
    if len(seg) == 0:
        return None
    ft = seg.t_err.dtype
    n = ft.type(len(seg))
    return float(np.cumsum(seg.t_err, dtype=ft)[-1] / n), float(np.cumsum(seg.r_err, dtype=ft)[-1] / n)


def errors_by_length(seg: SegmentErrors, lengths=LENGTHS, min_segments: int = 3) -> list[dict]:
    """Per nominal length: mean t_err and r_err, as the devkit's ``*_tl.txt``/``*_rl.txt`` plots.

    The devkit plots a length only where it has more than 2.5 segments; fewer gives None here.
    """
    out = []
    for L in lengths:
        sel = np.abs(seg.length.astype(np.float64) - L) < 1.0
        n = int(sel.sum())
        m = mean_errors(_subset(seg, sel)) if n >= min_segments else None
        out.append({"length_m": float(L), "segments": n, "t_err": None if m is None else m[0], "r_err": None if m is None else m[1]})
    return out


def errors_by_speed(seg: SegmentErrors, min_segments: int = 3) -> list[dict]:
    """Per speed bin 2, 4, ..., 24 m/s (|speed - v| < 2), as the devkit's ``*_ts.txt`` plots."""
    out = []
    for v in np.arange(2.0, 25.0, 2.0, dtype=np.float32):
        sel = np.abs(seg.speed - v) < 2.0
        n = int(sel.sum())
        m = mean_errors(_subset(seg, sel)) if n >= min_segments else None
        out.append({"speed_mps": float(v), "segments": n, "t_err": None if m is None else m[0], "r_err": None if m is None else m[1]})
    return out


def _subset(seg: SegmentErrors, sel: np.ndarray) -> SegmentErrors:
    return SegmentErrors(**{f: getattr(seg, f)[sel] for f in SegmentErrors.__dataclass_fields__})


def _dtype(precision: str):
    if precision not in ("float32", "float64"):
        raise ValueError(f"precision must be 'float32' (the devkit's) or 'float64', got {precision!r}")
    return np.float32 if precision == "float32" else np.float64
