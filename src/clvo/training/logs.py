"""A training run's logs: its CSV files across resumes (read by ``clvo reproduce`` without Lightning),
the summary ``clvo train`` ends with, and Lightning's start-up chatter kept quiet."""

from pathlib import Path


def quiet_lightning() -> None:
    """Lightning's start-up lines (accelerators found, tips) would bury clvo's own progress; its
    warnings still show."""
    import logging

    import lightning  # noqa: F401  (it sets its loggers' level on import)

    logging.getLogger("lightning.pytorch").setLevel(logging.WARNING)
    logging.getLogger("lightning.fabric").setLevel(logging.WARNING)


def keep_earlier_log(csv_dir: Path) -> Path | None:
    """Lightning's CSV logger deletes ``metrics.csv`` when a run is resumed: the earlier
    attempt's log moves to ``metrics.partN.csv`` first (N = 0, 1, ...), to be read before it."""
    f = csv_dir / "metrics.csv"
    if not f.is_file():
        return None
    n = len(list(csv_dir.glob("metrics.part*.csv")))
    return f.rename(csv_dir / f"metrics.part{n}.csv")


def csv_logs(csv_dir: Path) -> list[Path]:
    """A run's CSV logs, oldest first (see :func:`keep_earlier_log`)."""
    parts = sorted(csv_dir.glob("metrics.part*.csv"), key=lambda p: int(p.stem.removeprefix("metrics.part")))
    return parts + ([csv_dir / "metrics.csv"] if (csv_dir / "metrics.csv").is_file() else [])


def stage_summary(csv_dir: Path, monitor: str = "val/t_err_pct") -> list[str]:
    """One line per curriculum stage of a run's CSV logs (its epochs, alpha, window and best
    ``monitor``) and one for the run's best epoch: what ``clvo train`` prints when it ends."""
    import csv
    import math

    rows = [r for f in csv_logs(csv_dir) for r in csv.DictReader(f.open()) if r.get("curriculum/stage")]
    if not rows:
        return []
    value = lambda r, key: float(r[key]) if r.get(key) and math.isfinite(float(r[key])) else None
    if not any(value(r, monitor) is not None for r in rows):  # no validation sequence long enough for a devkit segment
        monitor = "val/loss"
    stages: dict[int, list[dict]] = {}
    for r in rows:
        stages.setdefault(int(float(r["curriculum/stage"])), []).append(r)
    lines, best = [], None
    for k, rs in sorted(stages.items()):
        epochs = [int(r["epoch"]) for r in rs]
        scored = [(value(r, monitor), int(r["epoch"])) for r in rs if value(r, monitor) is not None]
        head = f"stage {k + 1}: epochs {min(epochs)}-{max(epochs)}, alpha {float(rs[0]['curriculum/alpha']):g}, window {int(float(rs[0]['curriculum/window']))}"
        if scored:
            v, e = min(scored)
            head += f", best {monitor} {v:.4g} (epoch {e})"
            best = min(best, (v, e)) if best else (v, e)
        lines.append(head)
    if best:
        lines.append(f"best {monitor} {best[0]:.4g} at epoch {best[1]}: checkpoints/best.ckpt")
    return lines
