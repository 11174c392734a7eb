"""A training run's CSV logs across resumes (read by ``clvo reproduce`` without Lightning)."""

from pathlib import Path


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
