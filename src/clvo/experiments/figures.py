"""The report's figures, from the arrays :func:`.results.collect` read back from the runs' files:
Fig. 5 (top views against ground truth), Fig. 6 (errors against path length and speed),
Fig. 9 (validation errors against epoch for the curriculum ablation, or for every learned row where
there is none, stage switches marked),
Fig. 8 (one human-motion sequence: top view, pose components, CDF of the absolute error) and
Fig. 7 (estimates over the GPS track, for data without ground truth)."""

from pathlib import Path

import numpy as np

from ..evaluation.kitti_devkit import errors_by_length, errors_by_speed
from ..evaluation.plots import draw_ate_cdf, draw_top_view, pyplot, save

DEG = 180.0 / np.pi

TAB10 = ["tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
# matplotlib's tab20 pairs, dark then light, for plans with more than ten rows
TAB20 = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#7f7f7f",
         "#ff9896", "#aec7e8", "#98df8a", "#ffbb78", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5", "#c7c7c7"]


def colours(names: list[str]) -> dict[str, str]:
    """A distinct colour per name (up to 20; then they repeat)."""
    cycle = TAB10 if len(names) <= len(TAB10) else TAB20
    return {n: cycle[i % len(cycle)] for i, n in enumerate(names)}


def _top_view_grid(sequences: list[str], draw, title: str, path: Path) -> Path:
    """One equal-axes panel per sequence, three to a row; ``draw(ax, name)`` fills a panel."""
    plt = pyplot()
    n = len(sequences)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(max(5.2 * cols, 7.0), 5.0 * rows), squeeze=False)
    for ax, name in zip(axes.flat, sequences):
        draw(ax, name)
        ax.set_title(f"sequence {name}")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(loc="best", fontsize=8)
    fig.suptitle(title)
    return save(fig, path, dpi=90)


def trajectories(arrays: dict, sequences: list[str], path: Path, col: dict[str, str]) -> Path | None:
    """Fig. 5: one top-view panel (x right, z forward) per test sequence, every method's first
    finished seed against ground truth, equal axes."""
    methods = [m for m, a in arrays.items() if a["tracks"]]
    if not methods:
        return None

    def draw(ax, name):
        have = [m for m in methods if name in arrays[m]["tracks"]]
        gt = arrays[have[0]]["tracks"][name][0]
        draw_top_view(ax, gt[:, [0, 2], 3], [(m, arrays[m]["tracks"][name][1][:, [0, 2], 3], col[m]) for m in have])

    return _top_view_grid(sequences, draw, "Top views of the test sequences (first finished seed of each method)", path)


def errors_vs_length_and_speed(arrays: dict, path: Path, col: dict[str, str]) -> Path | None:
    """Fig. 6: t_err (%) and r_err (deg/m) against segment length and against speed, every
    method's segments pooled over its seeds and test sequences (the devkit's plots)."""
    methods = [m for m, a in arrays.items() if a["segments"] is not None and len(a["segments"])]
    if not methods:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for m in methods:
        seg = arrays[m]["segments"]
        for row, (rows, x_key) in enumerate([(errors_by_length(seg), "length_m"), (errors_by_speed(seg), "speed_mps")]):
            ok = [r for r in rows if r["t_err"] is not None]
            if not ok:
                continue
            x = [r[x_key] * (3.6 if x_key == "speed_mps" else 1.0) for r in ok]
            axes[row, 0].plot(x, [r["t_err"] * 100 for r in ok], "-o", ms=4, color=col[m], label=m)
            axes[row, 1].plot(x, [r["r_err"] * DEG for r in ok], "-o", ms=4, color=col[m], label=m)
    for row, xl in enumerate(["path length (m)", "speed (km/h)"]):
        axes[row, 0].set_ylabel("translation error (%)")
        axes[row, 1].set_ylabel("rotation error (deg/m)")
        for ax in axes[row]:
            ax.set_xlabel(xl)
            ax.set_ylim(bottom=0)
            ax.grid(alpha=0.3)
    axes[0, 1].legend(loc="best", fontsize=8)
    fig.suptitle("KITTI segment errors against path length and speed (test sequences, all seeds)")
    return save(fig, path, dpi=90)


def validation_curves(arrays: dict, labels: dict[str, str], path: Path, col: dict[str, str], title: str) -> Path | None:
    """Fig. 9: validation t_err and r_err against epoch (the validation loss where no sequence is long
    enough for the devkit's segments) for the rows in ``labels``: the curriculum ablation's, or each
    learned row's, to show where its error stopped falling; thin lines per seed, the mean over the
    seeds that reached an epoch thick, stage switches of the first seed as dotted lines."""
    rows = [(m, labels[m]) for m in labels if any(arrays.get(m, {}).get("curves", {}).values())]  # a run without logged epochs draws nothing
    if not rows:
        return None
    has_t = any(r.get("t_err_pct") is not None for m, _ in rows for c in arrays[m]["curves"].values() for r in c)
    panels = ([("t_err_pct", "validation translation error (%)"), ("r_err_deg_per_100m", "validation rotation error (deg/100 m)")] if has_t
              else [("loss", "validation loss (log scale)")])
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels) + (0 if has_t else 1), 4.5), squeeze=False)
    axes = axes[0]
    for m, label in rows:
        curves = [c for c in arrays[m]["curves"].values() if c]
        for k, (ax, (key, _)) in enumerate(zip(axes, panels)):
            for c in curves:
                ax.plot([r["epoch"] + 1 for r in c], [r[key] if r.get(key) is not None else np.nan for r in c], "-", color=col[m], lw=0.6, alpha=0.45)
            n = max(len(c) for c in curves)
            mean = [np.nanmean([c[e][key] if e < len(c) and c[e].get(key) is not None else np.nan for c in curves]) for e in range(n)]
            ax.plot(np.arange(1, n + 1), mean, "-", color=col[m], lw=2.0, label=label if k == 0 else None)
            first = curves[0]
            for a, b in zip(first, first[1:]):
                if b["stage"] != a["stage"]:
                    ax.axvline(a["epoch"] + 1.5, color=col[m], ls=":", lw=1.0)
    for ax, (key, ylabel) in zip(axes, panels):
        ax.set_xlabel("epoch")
        ax.set_ylabel(ylabel)
        if key == "loss":
            ax.set_yscale("log")  # rows of other loss weights (zeta) lie decades apart
        else:
            ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    note = "" if has_t else "\nthe loss's scale changes with alpha and with each row's zeta"
    fig.suptitle(f"{title} (dotted: stage switches){note}", fontsize=10 if note else None)
    return save(fig, path, dpi=90)


def alpha_sweep(points: list[tuple], path: Path) -> Path | None:
    """Fig. 2: test t_err and r_err after a first stage trained at each alpha, each normalised by
    its largest value over the sweep (alpha = 0 is the composite loss alone, 1 the relative); bars
    one sample sd over seeds where a row has several."""
    points = sorted(p for p in points if p[1] is not None and p[2] is not None)
    if len(points) < 2:
        return None
    plt = pyplot()
    a, t, r, t_sd, r_sd = (np.array([np.nan if v is None else v for v in x], dtype=float) for x in zip(*points))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.errorbar(a, t / t.max(), yerr=np.nan_to_num(t_sd) / t.max(), fmt="-o", capsize=3, color="tab:red", label="translation error")
    ax.errorbar(a, r / r.max(), yerr=np.nan_to_num(r_sd) / r.max(), fmt="-s", capsize=3, color="tab:blue", label="rotation error")
    ax.set_xlabel("alpha (first stage)")
    ax.set_ylabel("normalised error")
    top = max(float(np.max((t + np.nan_to_num(t_sd)) / t.max())), float(np.max((r + np.nan_to_num(r_sd)) / r.max())))
    ax.set_ylim(0, 1.05 * top)
    ax.grid(alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("First-stage errors against alpha")
    return save(fig, path, dpi=90)


def pose_components(arrays: dict, sequence: str, path: Path, col: dict[str, str]) -> Path | None:
    """Fig. 8: for one test sequence, (a) the top view, (b) x, y, z, roll, pitch and yaw against
    frame, and (c) the CDF of the absolute position error, every method's first finished seed
    against ground truth. Angles are the camera's: yaw about y (down), pitch about x, roll about z."""
    from ..geometry.np_se3 import yaw_pitch_roll

    methods = [m for m, a in arrays.items() if sequence in a["tracks"]]
    if not methods:
        return None
    plt = pyplot()
    gt = arrays[methods[0]]["tracks"][sequence][0]
    tracks = [("ground truth", gt, "k")] + [(m, arrays[m]["tracks"][sequence][1], col[m]) for m in methods]
    fig = plt.figure(figsize=(15, 7.5))
    grid = fig.add_gridspec(3, 4)
    top = fig.add_subplot(grid[:, 0])
    draw_top_view(top, gt[:, [0, 2], 3], [(label, T[:, [0, 2], 3], c) for label, T, c in tracks[1:]])
    top.set_title("(a) top view")
    top.legend(loc="best", fontsize=8)
    names = ["x (m)", "y (m)", "z (m)", "roll (deg)", "pitch (deg)", "yaw (deg)"]
    for k, name in enumerate(names):
        ax = fig.add_subplot(grid[k % 3, 1 + k // 3])
        for _label, T, c in tracks:
            if k < 3:
                v = T[:, k, 3]
            else:
                yaw, pitch, roll = yaw_pitch_roll(T[:, :3, :3]).T * DEG
                v = (roll, pitch, yaw)[k - 3]
            ax.plot(v, "-", color=c, lw=1.6 if c == "k" else 1.0)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
        if k % 3 == 2:
            ax.set_xlabel("frame")
        if k == 0:
            ax.set_title("(b) pose components")
    ax = fig.add_subplot(grid[:, 3])
    draw_ate_cdf(ax, {m: arrays[m]["ate_errors"][sequence] for m in methods if sequence in arrays[m]["ate_errors"]}, col)
    ax.set_title("(c) CDF of the absolute error")
    return save(fig, path, dpi=90)


def over_gps(arrays: dict, sequences: list[str], path: Path, col: dict[str, str]) -> Path | None:
    """Fig. 7 without the map: one panel per test sequence, every method's first finished seed
    aligned (Sim(3)) onto the GPS track, east against north."""
    methods = [m for m, a in arrays.items() if a.get("gps_tracks")]
    if not methods:
        return None

    def draw(ax, name):
        have = [m for m in methods if name in arrays[m]["gps_tracks"]]
        gps = arrays[have[0]]["gps_tracks"][name][0][:, :2] if have else None
        draw_top_view(ax, gps, [(m, arrays[m]["gps_tracks"][name][1][:, :2], col[m]) for m in have],
                      (".", "0.35", "GPS (at the frame times)"), ("east (m)", "north (m)"))

    return _top_view_grid(sequences, draw, "Estimates aligned onto GPS (compared with GPS, not ground truth)", path)
