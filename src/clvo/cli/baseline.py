"""``clvo baseline mono|stereo``: classical VO on KITTI-layout sequences, written as KITTI
trajectories with a per-frame log."""

import argparse

HELP = "run a classical VO baseline (VISO2-M-like mono with camera-height scale, or VISO2-S-like stereo)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("baseline", help=HELP, description=HELP)
    p.add_argument("method", choices=["mono", "stereo"])
    p.add_argument("--data", required=True, help="KITTI-layout root")
    p.add_argument("--sequences", nargs="+", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--camera-height", type=float, default=1.65, help="metres above the road (mono scale)")
    p.add_argument("--scale", default="height", choices=["height", "gt"], help="mono scale: camera height, or ground truth (diagnosis only)")
    return p


def run(args) -> int:
    from pathlib import Path

    from ..baselines.sequence import flagged_frames, run_baseline, write_log
    from ..io import write_kitti_poses

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.sequences:
        poses, log = run_baseline(args.method, args.data, name, args.camera_height, args.scale, progress=True)
        write_kitti_poses(out / f"{name}.txt", poses)
        write_log(out / f"{name}_log.csv", log)
        label = " (scale from ground truth: diagnosis only)" if args.scale == "gt" and args.method == "mono" else ""
        print(f"{args.method} {name}: {len(poses)} poses, {flagged_frames(log)} frames flagged{label} -> {out / (name + '.txt')}")
    return 0
