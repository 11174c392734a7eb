"""``clvo baseline mono|stereo``: classical VO on KITTI-layout sequences (or on one recording of
any layout, ``--from FORMAT SRC``), written as KITTI trajectories with a per-frame log."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier
from .sources import add_source_options, camera_height, read_source

HELP = "run a classical VO baseline (VISO2-M-like mono with camera-height scale, or VISO2-S-like stereo)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("baseline", help=HELP, description=HELP, formatter_class=HelpFormatter)
    p.add_argument("method", choices=["mono", "stereo"], help="mono: VISO2-M-like (scale from the camera height); stereo: VISO2-S-like")
    p.add_argument("--data", help="KITTI-layout root (or name one recording of any layout with --from FORMAT SRC)")
    p.add_argument("--sequences", nargs="+", help="sequences of --data")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for NN.txt and NN_log.csv")
    p.add_argument("--camera-height", default="1.65", metavar="METRES", help="metres above the road (mono scale); 'none' for a handheld "
                   "camera that sees no road: poses up to scale (align them, e.g. clvo metrics --align 7dof)")
    p.add_argument("--scale", default="height", choices=["height", "gt"], help="mono scale: camera height, or ground truth (diagnosis only)")
    p.add_argument("--name", default="00", help="with --from: the name of the written trajectory")
    add_overwrite(p, "trajectories")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_source_options(p, required=False)  # its --camera also picks the left camera of --data: image_0 where present, else image_2
    return p


def run(args) -> int:
    from pathlib import Path

    from ..baselines.sequence import flagged_frames, run_baseline, run_on_recording, write_log
    from ..io import write_kitti_poses

    if bool(args.data) == bool(args.recording):
        raise ValueError("give either --data ROOT --sequences NN ... (KITTI layout) or --from FORMAT SRC (one recording)")
    if args.data and not args.sequences:
        raise ValueError("--data needs --sequences NN ...")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"--out {out} is a file; give a folder")
    height = camera_height(args.camera_height)
    if height is None and args.scale == "gt":
        raise ValueError("--camera-height none gives poses up to scale; --scale gt takes the scale from the ground truth instead: give one")
    names = list(args.sequences) if args.data else [args.name]
    refuse_earlier([out / f"{n}.txt" for n in names], args.overwrite)
    jobs = [(n, None) for n in names] if args.data else [(args.name, read_source(args))]
    for name, rec in jobs:
        if rec is None:
            poses, log = run_baseline(args.method, args.data, name, height, args.scale, progress=not args.no_progress, camera=args.camera or "auto")
        else:
            poses, log = run_on_recording(args.method, rec, height, args.scale, progress=not args.no_progress)
        out.mkdir(parents=True, exist_ok=True)
        write_kitti_poses(out / f"{name}.txt", poses)
        write_log(out / f"{name}_log.csv", log)
        label = " (scale from ground truth: diagnosis only)" if args.scale == "gt" and args.method == "mono" else ""
        if height is None and args.method == "mono":
            label = " (no road: up to scale)"
        print(f"{args.method} {name}: {len(poses)} poses, {flagged_frames(log)} frames flagged{label} -> {out / (name + '.txt')}")
    return 0
