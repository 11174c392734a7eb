"""How ``clvo adapt``'s settings were chosen: the shipped model adapted on rendered validation
replays, never on the real test clips. The first 160 poses of KITTI 00, 02, 03, 04, 05, 07, 09
and 10 (not 06 and 01, whose real frames are the test) replayed under a randomized look, each with
its own draw (``clvo synth --preset randomized --seed 20NN``, 128x384: the shipped model's
training size), the camera height the render drew as the known height. One adaptation seed a
setting; the settings change the adaptation loop's knobs from the earlier default (300 steps at a
learning rate of 1e-4) one at a time, then together; '' is today's default. Ground truth is read
only to score. The correspondences are the default's for every setting that does not change how
they are made; one that does (``CORRESPONDENCE_FIELDS``: the flow, its forward-backward check, the
road region, ``road_align``; until 2026-12-24 these too got the default's and changed nothing)
gets its own, sampled as the default's, and one that adapts the cascade first
(``cascade_steps``) gets its own copy of the model and its correspondences from it; the
last column is then the cascade's census loss after its adaptation. README's cascade table:
``--set '' cascade_steps=200,smooth_weight=0 cascade_steps=200,smooth_weight=0.05`` (35 min here).

Run: .venv/bin/python benchmarks/adapt_validation.py [--checkpoint weights/clvo_tiny_synth.ckpt] [--set steps=150 ...]
(rendering the eight replays takes about 30 s; the whole comparison about 50 min here, ``--clip 51`` a third of it)
"""

import argparse
import copy
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "kitti_poses"
REPLAYS = ("00", "02", "03", "04", "05", "07", "09", "10")
# the earlier default (300 steps at lr 1e-4), one knob at a time from it, then the combinations; '' is today's default
OLD = "steps=300,lr=1e-4"
SETTINGS = ("", OLD, "steps=150,lr=1e-4", "steps=600,lr=1e-4", "steps=745,lr=1e-4", "steps=1200,lr=1e-4", "steps=300,lr=3e-5", "steps=300",
            f"{OLD},anchor=1e-3", f"{OLD},anchor=1e-1", f"{OLD},road_weight=0.3", f"{OLD},road_weight=3", "steps=600,lr=1e-4,anchor=1e-3",
            "steps=600")
# the settings that change the correspondences themselves (a seed changes only the adaptation's order: as the default's)
CORRESPONDENCE_FIELDS = ("flow", "fine_scale", "fb_relative", "fb_absolute", "points", "road_points", "road_top", "road_width", "road_align")
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def render(out: Path, frames: int, extra: tuple[str, ...] = (), seeds: str = "20") -> list[str]:
    """Render the replays that are not there yet (``extra``: more ``clvo synth`` options; replay NN's
    look drawn from seed ``seeds``NN); the names of those whose poses exist."""
    from clvo.cli.main import main

    done = []
    for n in REPLAYS:
        poses = SHARED / f"{n}.txt"
        if not poses.exists():
            continue
        if not (out / n / "poses" / f"{n}.txt").exists():
            assert main(["synth", "--preset", "randomized", "--seed", f"{seeds}{n}", "--sequences", n, "--frames", str(frames), "--size", "128x384",
                         "--motion", f"replay:{poses}", "--out", str(out / n), "--no-progress", "--overwrite", *extra]) == 0
        done.append(n)
    return done


def summary(scores: list[dict]) -> dict:
    """Mean, median and largest ATE after Sim(3), the mean |log path ratio| and each path ratio of a
    list of :func:`clvo.cli.adapt.trajectory_scores`."""
    ate = np.array([x["ate_sim3_m"] for x in scores])
    ratio = np.array([x["path_length_ratio"] for x in scores])
    return {"mean": ate.mean(), "median": np.median(ate), "largest": ate.max(), "log_ratio": np.abs(np.log(ratio)).mean(), "ratios": ratio}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    ap.add_argument("--data", default=str(ROOT / "runs" / "adapt-val"), help="where the replays are rendered (once)")
    ap.add_argument("--frames", type=int, default=160)
    ap.add_argument("--clip", type=int, default=0, help="adapt on the first N frames only (the shared real clips have 51)")
    ap.add_argument("--set", nargs="*", default=list(SETTINGS), help="settings to compare, each KEY=VALUE[,KEY=VALUE...] ('' is the default)")
    args = ap.parse_args()
    if not SHARED.is_dir():
        sys.exit(f"{SHARED} is missing: the replays follow KITTI's ground-truth poses from ../shared/data")

    from clvo.adaptation.adapt import adapt, correspondences, load_frames
    from clvo.adaptation.cascade import adapt_cascade
    from clvo.adaptation.config import config_from_overrides
    from clvo.cli.adapt import trajectory_scores
    from clvo.recordings.readers import read_kitti
    from clvo.training.predict import predict_relative, trajectory_from_relative

    data = Path(args.data)
    names = render(data, args.frames)
    scores: dict[str, list] = {s: [] for s in args.set}
    cascade: dict[str, list] = {s: [] for s in args.set}  # the clip's flow loss after the cascade's adaptation
    before = []
    for n in names:
        rec = read_kitti(data / n, n, "auto")
        height = json.loads((data / n / "manifest.json").read_text())["sequences"][n]["look"]["height_m"]
        base = config_from_overrides([], camera_height=height)
        d = load_frames(args.checkpoint, rec, base)
        n_frames = args.clip or len(d["frames"])
        model, norm, K, frames, gt = d["model"], d["normalizer"], d["K"], d["frames"][:n_frames], rec.poses[:n_frames]
        c = correspondences(model, frames, norm, K, base, d["fine"][:n_frames])
        before.append(trajectory_scores(gt, trajectory_from_relative(predict_relative(model, frames, norm))))
        start = copy.deepcopy(model.regressor.state_dict())
        for s in args.set:
            cfg = config_from_overrides([kv for kv in s.split(",") if kv], camera_height=height)
            model.regressor.load_state_dict(start)
            m, cs = model, c
            if any(getattr(cfg, f) != getattr(base, f) for f in CORRESPONDENCE_FIELDS):  # its own correspondences (sampled as seed 0's)
                cs = correspondences(model, frames, norm, K, dataclasses.replace(cfg, seed=base.seed), d["fine"][:n_frames])
            if cfg.cascade_steps:  # the cascade adapts first: its own copy, and the pose head's features and flow from it
                m = copy.deepcopy(model)
                cascade[s].append(adapt_cascade(m, frames, norm, cfg, progress=False)["loss_after"])
                cs = correspondences(m, frames, norm, K, cfg, d["fine"][:n_frames])
            adapt(m, cs, K, cfg, progress=False)
            scores[s].append(trajectory_scores(gt, trajectory_from_relative(predict_relative(m, frames, norm))))
        print(f"{n}: before {before[-1]['ate_sim3_m']:.3f} m; " + ", ".join(f"{s or 'default'} {v[-1]['ate_sim3_m']:.3f}" for s, v in scores.items()),
              flush=True)

    def row(label, sc):
        m = summary(sc)
        return [label, f"{m['mean']:.3f}", f"{m['median']:.3f}", f"{m['log_ratio']:.3f}", " ".join(f"{r:.2f}" for r in m["ratios"])]

    rows = [row("before adaptation", before) + [""]] + [row(s or "default", sc) + [cascade_census(cascade[s])] for s, sc in scores.items()]
    print_table(f"clvo adapt on validation replays {' '.join(names)} ({args.clip or args.frames} frames, seed 0); {Path(args.checkpoint).name}",
                ["setting", "mean ATE Sim(3) m", "median", "mean |log path ratio|", "path ratios", "cascade's census loss after"], rows)


def cascade_census(logs: list[dict]) -> str:
    """The mean census term after the cascade's adaptation over the replays ('' where it did not adapt)."""
    return f"{np.mean([x['census'] for x in logs]):.4f}" if logs else ""


if __name__ == "__main__":
    main()
