"""Comparison of an estimated trajectory with a GPS track, for data without ground truth (the
paper's Malaga experiment, Fig. 7). GPS is noisy at the metre level: the numbers say how far the
estimate lies from GPS, not from the truth, and every output is labelled so."""

from dataclasses import dataclass

import numpy as np

from .align import umeyama


def gps_at(gps: np.ndarray, stamps: np.ndarray, max_gap: float) -> tuple[np.ndarray, np.ndarray]:
    """GPS positions linearly interpolated to ``stamps``, and the mask of stamps two fixes at most
    ``max_gap`` s apart bracket."""
    t = gps[:, 0]
    k = np.clip(np.searchsorted(t, stamps, side="right") - 1, 0, max(len(t) - 2, 0))
    j = np.minimum(k + 1, len(t) - 1)
    dt = t[j] - t[k]
    ok = (stamps >= t[0]) & (stamps <= t[-1]) & (dt <= max_gap)
    u = np.where(dt > 0, (stamps - t[k]) / np.where(dt > 0, dt, 1), 0.0)[:, None]
    return gps[k, 1:] + u * (gps[j, 1:] - gps[k, 1:]), ok


@dataclass
class GpsComparison:
    stamps: np.ndarray  # (N,) times of the compared estimates
    gps: np.ndarray  # (N, 3) GPS positions there
    aligned: np.ndarray  # (N, 3) estimated positions after alignment onto GPS
    errors: np.ndarray  # (N,) distances, metres
    scale: float
    alignment: str

    def summary(self) -> dict:
        e = self.errors
        return {"compared_with": "GPS (not ground truth)", "alignment": self.alignment, "positions": int(len(e)),
                "rmse_m": float(np.sqrt(np.mean(e * e))), "mean_m": float(e.mean()), "median_m": float(np.median(e)),
                "max_m": float(e.max()), "std_m": float(e.std()), "scale": self.scale,
                "duration_s": float(self.stamps[-1] - self.stamps[0])}


def compare_with_gps(positions: np.ndarray, stamps: np.ndarray, gps: np.ndarray, alignment: str = "7dof", max_gap: float = 2.0) -> GpsComparison:
    """Align estimated camera positions onto the GPS track (Sim(3) ``7dof`` or SE(3) ``6dof``, Umeyama
    on positions associated by time) and measure the distances."""
    if alignment not in ("6dof", "7dof"):
        raise ValueError(f"a GPS comparison aligns with 6dof (SE(3)) or 7dof (Sim(3)), got {alignment!r}")
    at, ok = gps_at(gps, np.asarray(stamps, dtype=np.float64), max_gap)
    if ok.sum() < 3:
        raise ValueError(f"only {int(ok.sum())} estimated poses fall within the GPS track's time span "
                         f"({gps[0, 0]:.3f}..{gps[-1, 0]:.3f} s; estimate {stamps[0]:.3f}..{stamps[-1]:.3f} s): are both on one clock?")
    x, y = positions[ok], at[ok]
    R, t, c = umeyama(x, y, with_scale=alignment == "7dof")
    aligned = c * x @ R.T + t
    return GpsComparison(stamps[ok], y, aligned, np.linalg.norm(aligned - y, axis=1), c, alignment)


def plot_over_gps(name: str, cmp: GpsComparison, path, label: str = "estimate"):
    """Top view (east, north) of the aligned estimate over the GPS track."""
    from .plots import top_view

    return top_view(f"Sequence {name}: compared with GPS, not ground truth", cmp.gps[:, :2], cmp.aligned[:, :2], path,
                    (".", "0.4", "GPS"), f"{label} ({cmp.alignment} onto GPS)", axes=("east (m)", "north (m)"))
