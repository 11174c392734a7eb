"""How the shipped model's exposure rule (``data.exposure``) was chosen: frames darker than its
renders, brought or not to their brightness before the model reads them, on the rendered
validation replays of ``adapt_validation.py`` (the first 160 poses of KITTI 00, 02, 03, 04, 05, 07,
09 and 10 under randomized looks; never 06 and 01, whose real frames are the test), as rendered and
under one gain a replay that makes its mean grey 0.25, 0.40 and 0.55 (the renders' is 0.49-0.75,
their mean 0.62; real grey cameras are darker). Candidates: none; ``clip``, one gain for the whole
recording to the training frames' mean grey (the normaliser's); ``frame``, each frame its own gain
to it (what ``data.exposure`` does); ``affine``, each frame's mean and contrast mapped to the
training frames' mean and mean per-frame standard deviation. Nothing is trained; ground truth only
scores. ``--seeds 21`` scores the same motions under the second set of looks; ``--real`` adds the
shared real clips (the test: once, after the choice).

Run: .venv/bin/python benchmarks/exposure_validation.py [--seeds 21] [--real]
(about 20 s a candidate and look here once the replays are rendered, which takes about 40 s)
"""

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from adapt_validation import ROOT, SHARED, render, summary  # noqa: E402

LOOKS = ("rendered", 0.25, 0.40, 0.55)
CANDIDATES = ("none", "clip", "frame", "affine")
TRAIN_STD = 0.2095  # the shipped model's training frames' mean per-frame std of grey (every 25th frame of its 89 streets)


def frames_as_they_come(rec, spec) -> np.ndarray:
    """``rec``'s frames as the model's input (``spec``, its FrameSpec), no exposure applied."""
    from clvo.recordings.frames import model_frames

    return np.stack([f for _, f in model_frames(rec, dataclasses.replace(spec, exposure=None))])


def candidate(name: str, frames: np.ndarray, target: float) -> np.ndarray:
    """``frames`` (N, H, W, 3) uint8 as candidate ``name`` brings them to the training mean grey
    ``target`` (``exposed`` of a whole clip: one gain for all its frames)."""
    from clvo.recordings.frames import exposed

    if name == "none":
        return frames
    if name == "clip":
        return exposed(frames, target)
    if name == "frame":
        return np.stack([exposed(f, target) for f in frames])
    x = frames.astype(np.float32)
    m, s = x.mean(axis=(1, 2, 3), keepdims=True), x.mean(-1).std(axis=(1, 2))[:, None, None, None]
    return np.clip(target * 255 + (x - m) * (TRAIN_STD / np.maximum(s / 255, 1e-3)) + 0.5, 0, 255).astype(np.uint8)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    ap.add_argument("--seeds", default="20", help="the looks: replay NN drawn from seed SEEDSNN (20: the set that chose)")
    ap.add_argument("--data", help="where the replays are rendered (once); default runs/adapt-val for seeds 20, else runs/photo-valSEEDS")
    ap.add_argument("--candidates", nargs="*", default=list(CANDIDATES), choices=CANDIDATES)
    ap.add_argument("--real", action="store_true", help="then the shared real clips 06 and 01 (the test)")
    args = ap.parse_args()
    if not SHARED.is_dir():
        sys.exit(f"{SHARED} is missing: the replays follow KITTI's ground-truth poses from ../shared/data")
    import torch

    from clvo.cli.adapt import trajectory_scores
    from clvo.recordings.frames import FrameSpec, exposed
    from clvo.recordings.readers import read_kitti
    from clvo.training.checkpoint import load_trained
    from clvo.training.predict import predict_relative, trajectory_from_relative

    torch.set_num_threads(2)
    model, norm, cfg = load_trained(args.checkpoint)
    spec = FrameSpec.of(cfg)
    target = spec.exposure or float(np.mean(norm.mean))  # the level the model names, else its training frames' mean grey
    print(f"frames brought to a mean grey of {target:.4f} (the model's config names {spec.exposure})")
    data = Path(args.data or ROOT / "runs" / ("adapt-val" if args.seeds == "20" else f"photo-val{args.seeds}"))
    recs = {n: read_kitti(data / n, n, "auto") for n in render(data, 160, seeds=args.seeds)}
    frames = {n: frames_as_they_come(r, spec) for n, r in recs.items()}

    def score(f, poses):
        return trajectory_scores(poses, trajectory_from_relative(predict_relative(model, f, norm)))

    rows = []
    for c in args.candidates:
        per = {look: [score(candidate(c, f if look == "rendered" else exposed(f, look), target), recs[n].poses) for n, f in frames.items()]
               for look in LOOKS}
        every = summary([s for v in per.values() for s in v])
        rows.append([c, f"{every['mean']:.3f}", f"{every['log_ratio']:.3f}",
                     *(f"{summary(v)['mean']:.3f} / {np.exp(np.log(summary(v)['ratios']).mean()):.2f}" for v in per.values())])
        print(" | ".join(rows[-1]), flush=True)
    print_table(f"exposure candidates on the replays {' '.join(recs)} (looks {args.seeds}NN; 160 frames; {4 * len(recs)} clips)",
                ["candidate", "mean ATE Sim(3) m", "mean |log path ratio|",
                 *(f"{look if look == 'rendered' else f'mean grey {look:.2f}'}: ATE / geometric-mean path ratio" for look in LOOKS)], rows)
    if args.real:
        kitti = ROOT.parent / "shared" / "data" / "kitti_mini"
        rows = []
        for n in ("06", "01"):
            rec = read_kitti(kitti, n, "auto")
            f = frames_as_they_come(rec, spec)
            for c in args.candidates:
                s = score(candidate(c, f, target), rec.poses)
                rows.append([n, f"{f.mean() / 255:.3f}", c, f"{s['ate_sim3_m']:.3f}", f"{s['path_length_ratio']:.3f}"])
        print_table("the shared real clips (51 frames; the test, after the choice)",
                    ["clip", "mean grey", "candidate", "ATE Sim(3) m", "path ratio"], rows)


if __name__ == "__main__":
    main()
