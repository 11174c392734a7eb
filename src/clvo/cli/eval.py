"""``clvo eval``: a trained model on KITTI-layout sequences -> trajectories, metrics, plots."""

import argparse

HELP = "run a trained model on sequences and evaluate it (KITTI trajectories, metrics.json, plots)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("eval", help=HELP, description=HELP)
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--data", required=True, help="KITTI-layout root")
    p.add_argument("--sequences", nargs="+", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--camera", default="auto")
    p.add_argument("--cache-dir", default="runs/cache", help="decoded frames are cached here (memory-mapped), as in training")
    p.add_argument("--no-plots", action="store_true")
    return p


def run(args) -> int:
    from pathlib import Path

    from ..data.cache import cached_frames
    from ..data.kitti import find_sequence
    from ..evaluation.plots import write_plots
    from ..evaluation.report import evaluate_sequences, format_table, write_report
    from ..evaluation.sequences import SequencePair
    from ..io import Trajectory, write_kitti_poses
    from ..training.checkpoint import load_trained
    from ..training.predict import predict_relative, trajectory_from_relative

    model, norm, cfg = load_trained(args.checkpoint)
    H, W = cfg["model"]["height"], cfg["model"]["width"]
    out = Path(args.out)
    pairs = []
    for name in args.sequences:
        files = find_sequence(args.data, name, args.camera)
        frames = cached_frames(files.images, H, W, args.cache_dir, name)
        est = trajectory_from_relative(predict_relative(model, frames, norm, progress=True))
        write_kitti_poses(out / f"{name}.txt", est)
        pairs.append(SequencePair(name, Trajectory(files.poses), Trajectory(est)))
    result, arrays = evaluate_sequences(pairs)
    print(format_table(result))
    write_report(result, out)
    if not args.no_plots:
        write_plots(result, arrays, out)
    print(f"wrote trajectories and metrics to {out}")
    return 0
