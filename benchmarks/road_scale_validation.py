"""How ``clvo infer --camera-height`` reads the metric scale off the road (``clvo.adaptation.road_scale``)
and ``--refine`` each pair's rotation and direction off the flow (``clvo.adaptation.pose_refinement``),
chosen on rendered data only: the shipped model's poses as it reads them, then with each pair's
translation length read off the road, as it is and as a running median over 3, 5 and 9 pairs, then
refined first (Adam steps at a rate, as ``--refine``) and the road's scale over 5 pairs, on
the validation replays of ``adapt_validation.py`` (the first 160 poses of KITTI 00 02 03 04 05 07 09
10 under randomized looks, each its own camera height) and on the four streets of fast bends of
``shipped_validation.py``. Mean ATE after Sim(3), mean |log path-length ratio| and each render's
ratio; ground truth only scores. ``--real`` adds the shared real KITTI clips (the test: run it only
after the choice).

Run: .venv/bin/python benchmarks/road_scale_validation.py [--real]   (about 8 min here)
"""

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from adapt_validation import ROOT, render, summary  # noqa: E402
from shipped_validation import render_streets  # noqa: E402

WINDOWS = [1, 3, 5, 9]
REFINE = [(50, 1e-3), (100, 1e-3), (300, 1e-3), (300, 3e-3), (100, 3e-4), (200, 3e-4)]  # (steps, rate)
SHIPPED = ROOT / "weights" / "clvo_tiny_synth.ckpt"
REAL = ROOT.parent / "shared" / "data" / "kitti_mini"


def camera_height(root: Path, name: str) -> float:
    return json.loads((root / "manifest.json").read_text())["sequences"][name]["look"]["height_m"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(ROOT / "runs" / "adapt-val"), help="where the replays are rendered (once)")
    ap.add_argument("--bends", default=str(ROOT / "runs" / "bends-val"), help="where the streets of fast bends are rendered (once)")
    ap.add_argument("--real", action="store_true", help="also the shared real KITTI clips 06 and 01 (KITTI's camera, 1.65 m up)")
    args = ap.parse_args()
    from clvo.adaptation.adapt import correspondences, head_relative, load_frames
    from clvo.adaptation.config import AdaptConfig
    from clvo.adaptation.geometric import corrected
    from clvo.adaptation.road_alignment import travel_pitch
    from clvo.adaptation.road_scale import road_lengths, road_scaled
    from clvo.cli.adapt import trajectory_scores
    from clvo.recordings.readers import read_kitti
    from clvo.training.predict import trajectory_from_relative

    data, bends = Path(args.data), Path(args.bends)
    sets = {"the validation replays": [(read_kitti(data / n, n, "auto"), camera_height(data / n, n)) for n in render(data, 160)],
            "the streets of fast bends": [(read_kitti(bends, n, "auto"), camera_height(bends, n))
                                          for n in render_streets(bends, 5000, "--motion", "car-bends")]}
    if args.real:
        sets["the real KITTI clips (the test)"] = [(read_kitti(REAL, n, "auto"), 1.65) for n in ("06", "01")]
    for title, recs in sets.items():
        scores = {w: [] for w in ["as the model reads it", *WINDOWS, *REFINE]}
        t0, frames = time.time(), 0
        for rec, height in recs:
            cfg = AdaptConfig(camera_height=height)
            d = load_frames(str(SHIPPED), rec, cfg)
            c = correspondences(d["model"], d["frames"], d["normalizer"], d["K"], cfg, d["fine"])
            rel = head_relative(d["model"], c.features)
            pitch = travel_pitch(c.p1.numpy(), c.p2.numpy(), c.w.numpy(), d["K"]) or 0.0
            lengths = road_lengths(rel, c, d["K"], pitch, cfg)
            frames += len(d["frames"])
            scores["as the model reads it"].append(trajectory_scores(rec.poses, trajectory_from_relative(rel)))
            for w in WINDOWS:
                scaled, _ = road_scaled(rel, lengths, w)
                scores[w].append(trajectory_scores(rec.poses, trajectory_from_relative(scaled)))
            for steps, lr in REFINE:  # as clvo infer --refine --camera-height does it
                scaled, _ = corrected(rel, c, d["K"], pitch, dataclasses.replace(cfg, refine_steps=steps, refine_lr=lr, scale_window=5))
                scores[steps, lr].append(trajectory_scores(rec.poses, trajectory_from_relative(scaled)))
        rows = []
        for w, sc in scores.items():
            m = summary(sc)
            label = (w if isinstance(w, str) else f"refined ({w[0]} steps at {w[1]:g}), road scale over 5 pairs" if isinstance(w, tuple)
                     else f"road scale, median over {w} pair{'s' * (w > 1)}")
            rows.append([label, f"{m['mean']:.3f}", f"{m['median']:.3f}", f"{m['log_ratio']:.3f}", " ".join(f"{r:.2f}" for r in m["ratios"])])
        print_table(f"the shipped model on {title} ({len(recs)} clips, {time.time() - t0:.0f} s for {frames} frames and every row)",
                    ["poses", "mean ATE Sim(3) m", "median", "mean abs log path ratio", "path ratios"], rows)
        sys.stdout.flush()


if __name__ == "__main__":
    main()
