"""PNG plots of a metrics run (top views, errors against segment length as paper Fig. 6, ATE CDF)
and the panels that the report's figures (``experiments.figures``) draw with them."""

from pathlib import Path

import numpy as np

from .absolute import cdf


def pyplot():
    """matplotlib's pyplot on the Agg backend: files only, no display needed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path, dpi: int = 110) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def draw_top_view(ax, ref: np.ndarray | None, tracks, ref_style=("-", "k", "ground truth"), axes=("x (m)", "z (m)")) -> None:
    """An equal-axes top view on ``ax``: the (M, 2) reference with its start marked (``ref_style`` =
    format, colour, label), then each ``(label, (N, 2) points, colour)`` of ``tracks``."""
    if ref is not None:
        fmt, colour, label = ref_style
        ax.plot(ref[:, 0], ref[:, 1], fmt, color=colour, lw=2.0, ms=3, label=label)
        ax.plot(ref[0, 0], ref[0, 1], "ks", ms=6, label="start")
    for label, xy, colour in tracks:
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=1.2, label=label)
    ax.set(xlabel=axes[0], ylabel=axes[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)


def draw_ate_cdf(ax, errors: dict[str, np.ndarray], colours: dict[str, str] | None = None) -> None:
    """The cumulative distribution of each named set of per-frame position errors (paper Fig. 8c)."""
    for name, e in errors.items():
        x, y = cdf(e)
        ax.plot(x, y * 100, "-", color=(colours or {}).get(name), label=name)
    ax.set(xlabel="absolute position error (m)", ylabel="frames (%)")
    ax.set_ylim(0, 100)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)


def top_view(title: str, ref: np.ndarray, est: np.ndarray, path: Path, ref_style: tuple[str, str, str], label: str, axes=("x (m)", "z (m)")) -> Path:
    """An equal-axes top view of (N, 2) ``est`` over (M, 2) ``ref``; ``ref_style`` = (format, colour, label)."""
    fig, ax = pyplot().subplots(figsize=(6, 6))
    draw_top_view(ax, ref, [(label, est, "tab:red")], ref_style, axes)
    ax.set_title(title)
    ax.legend(loc="best")
    return save(fig, path)


def plot_top_view(name: str, gt: np.ndarray, est: np.ndarray, path: Path, label: str = "estimate") -> Path:
    """Bird's-eye view in the camera's x-z plane (KITTI: x right, z forward), equal axes."""
    return top_view(f"Sequence {name}: top view", gt[:, [0, 2], 3], est[:, [0, 2], 3], path, ("-", "k", "ground truth"), label)


def has_segments(result: dict) -> bool:
    """Whether any sequence is long enough for one KITTI segment (100 m at least)."""
    return any(r["t_err_pct"] is not None for r in result["pooled"]["by_length"])


def plot_errors_vs_length(result: dict, path: Path) -> Path:
    """Translation (%) and rotation (deg/100 m) errors per segment length, one line per sequence."""
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.2))
    series = [(n, s["by_length"]) for n, s in result["sequences"].items()]
    series.append(("pooled", result["pooled"]["by_length"]))
    for name, rows in series:
        L = [r["length_m"] for r in rows if r["t_err_pct"] is not None]
        if not L:
            continue
        style = dict(color="k", lw=2.2, marker="s") if name == "pooled" else dict(lw=1.2, marker="o", ms=4)
        axes[0].plot(L, [r["t_err_pct"] for r in rows if r["t_err_pct"] is not None], label=name, **style)
        axes[1].plot(L, [r["r_err_deg_per_100m"] for r in rows if r["r_err_deg_per_100m"] is not None], label=name, **style)
    axes[0].set_ylabel("translation error (%)")
    axes[1].set_ylabel("rotation error (deg / 100 m)")
    for ax in axes:
        ax.set_xlabel("path length (m)")
        ax.set_xticks([100, 200, 300, 400, 500, 600, 700, 800])
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[1].legend(loc="best", fontsize=8)
    fig.suptitle("KITTI segment errors against path length")
    return save(fig, path)


def plot_ate_cdf(errors: dict[str, np.ndarray], path: Path) -> Path:
    """Cumulative distribution of per-frame absolute position errors (paper Fig. 8c)."""
    fig, ax = pyplot().subplots(figsize=(6, 4.2))
    draw_ate_cdf(ax, errors)
    ax.set_title("CDF of absolute trajectory error")
    return save(fig, path)


PLOT_NAMES = ("trajectory_*.png", "errors_vs_length.png", "ate_cdf.png")


def remove_plots(out_dir: str | Path) -> list[Path]:
    """Removes the plots an earlier run left in ``out_dir``, so that a folder never shows two runs."""
    old = [p for pattern in PLOT_NAMES for p in Path(out_dir).glob(pattern)]
    for p in old:
        p.unlink()
    return old


def write_plots(result: dict, arrays: dict, out_dir: str | Path) -> list[Path]:
    """The plots of this run, after removing an earlier run's. The errors against path length only
    where a sequence has a segment of 100 m (KITTI's shortest): short recordings have none."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    remove_plots(out)
    paths = [plot_top_view(n, a["gt"], a["est"], out / f"trajectory_{n}.png") for n, a in arrays.items()]
    if has_segments(result):
        paths.append(plot_errors_vs_length(result, out / "errors_vs_length.png"))
    else:
        print("no sequence has a 100 m segment: no errors_vs_length.png (segment errors need 100 m of path at least)")
    paths.append(plot_ate_cdf({n: a["ate_errors"] for n, a in arrays.items()}, out / "ate_cdf.png"))
    return paths
