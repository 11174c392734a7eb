"""How the shipped model is chosen: candidate checkpoints scored, before any adaptation, on the
rendered validation replays of ``adapt_validation.py`` (the first 160 poses of KITTI 00, 02, 03,
04, 05, 07, 09 and 10 under randomized looks; never 06 and 01, whose real frames are the test).
Each candidate's mean ATE after Sim(3), its median, its mean |log path-length ratio| (the metric
scale) and each replay's ratio, beside the shipped model in the same run. Then the same on four
rendered streets of fast bends (``clvo synth --preset randomized --motion car-bends --seed 5000``,
160 frames: motorway ramps and country roads, where the camera yaws quickly at speed, which KITTI's
town replays lack). Ground truth only scores.

Run: .venv/bin/python benchmarks/shipped_validation.py CKPT [CKPT ...] (the shipped model is added first;
about 20 s a checkpoint here once the replays are rendered, which takes about 40 s)
"""

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from adapt_validation import ROOT, SHARED, render, summary  # noqa: E402


def scores(checkpoint: str, recs: dict) -> list[dict]:
    """Each replay's ATE(Sim3) and path ratio for ``checkpoint``'s predictions."""
    from clvo.adaptation.adapt import load_frames
    from clvo.adaptation.config import config_from_overrides
    from clvo.cli.adapt import trajectory_scores
    from clvo.training.predict import predict_relative, trajectory_from_relative

    out = []
    for rec in recs.values():
        d = load_frames(checkpoint, rec, config_from_overrides(["flow=cascade"]))  # no DIS frames: nothing adapts here
        out.append(trajectory_scores(rec.poses, trajectory_from_relative(predict_relative(d["model"], d["frames"], d["normalizer"]))))
    return out


def render_streets(out: Path, seed: int, *extra: str, frames: int = 160) -> list[str]:
    """Render four randomized streets 00-03 of ``seed`` (``extra``: more ``clvo synth`` options) if
    they are not there yet; their names."""
    from clvo.cli.main import main

    names = ["00", "01", "02", "03"]
    if not all((out / "poses" / f"{n}.txt").exists() for n in names):
        assert main(["synth", "--preset", "randomized", "--seed", str(seed), "--sequences", "00-03", "--frames", str(frames), *extra,
                     "--out", str(out), "--no-progress", "--overwrite"]) == 0
    return names


def label(checkpoint: str) -> str:
    """A checkpoint's name in the table: its path under runs/ (run/checkpoints/best.ckpt), else its file name."""
    path = Path(checkpoint).resolve()
    return str(path.relative_to(ROOT / "runs")) if path.is_relative_to(ROOT / "runs") else path.name


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoints", nargs="*", help="candidate clvo checkpoints")
    ap.add_argument("--data", default=str(ROOT / "runs" / "adapt-val"), help="where the replays are rendered (once)")
    ap.add_argument("--bends", default=str(ROOT / "runs" / "bends-val"), help="where the streets of fast bends are rendered (once)")
    args = ap.parse_args()
    if not SHARED.is_dir():
        sys.exit(f"{SHARED} is missing: the replays follow KITTI's ground-truth poses from ../shared/data")
    from clvo.recordings.readers import read_kitti

    data = Path(args.data)
    sets = {"the validation replays": {n: read_kitti(data / n, n, "auto") for n in render(data, 160)}}
    bends = Path(args.bends)
    sets["the streets of fast bends"] = {n: read_kitti(bends, n, "auto") for n in render_streets(bends, 5000, "--motion", "car-bends")}
    for title, recs in sets.items():
        rows = []
        for ck in [str(ROOT / "weights" / "clvo_tiny_synth.ckpt"), *args.checkpoints]:
            m = summary(scores(ck, recs))
            rows.append([label(ck), f"{m['mean']:.3f}", f"{m['median']:.3f}", f"{m['largest']:.3f}", f"{m['log_ratio']:.3f}",
                         " ".join(f"{r:.2f}" for r in m["ratios"])])
            print(" | ".join(rows[-1]), flush=True)
        print_table(f"candidates on {title} {' '.join(recs)} (160 frames, before adaptation)",
                    ["checkpoint", "mean ATE Sim(3) m", "median", "largest", "mean |log path ratio|", "path ratios"], rows)


if __name__ == "__main__":
    main()
