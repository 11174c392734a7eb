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


def grey_frames(files):
    import cv2

    from ..io import FormatError

    for f in files:
        img = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise FormatError(f, None, "cannot be decoded as an image")
        yield img


def run(args) -> int:
    import csv
    from pathlib import Path

    from ..baselines import MonoConfig, MonoVO, StereoVO
    from ..data.kitti import find_sequence, image_files
    from ..io import FormatError, read_kitti_calib, write_kitti_poses

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.sequences:
        seq_dir = Path(args.data) / "sequences" / name
        left_cam = "image_2" if (seq_dir / "image_2").is_dir() else "image_0"
        files = find_sequence(args.data, name, left_cam, need_poses=args.scale == "gt")
        calib = read_kitti_calib(seq_dir / "calib.txt")
        P = calib.get("P2" if left_cam == "image_2" else "P0")
        K = P[:, :3]
        if args.method == "mono":
            cfg = MonoConfig(camera_height=args.camera_height, scale_mode=args.scale)
            poses, log = MonoVO(K, cfg).run(grey_frames(files.images), files.poses, progress=True)
        else:
            right_cam = "image_3" if left_cam == "image_2" else "image_1"
            right_P = calib.get("P3" if left_cam == "image_2" else "P1")
            if right_P is None or not (seq_dir / right_cam).is_dir():
                raise FormatError(seq_dir, None, f"stereo needs {right_cam}/ and its projection matrix in calib.txt")
            baseline = (P[0, 3] - right_P[0, 3]) / right_P[0, 0]
            right = image_files(seq_dir / right_cam)
            poses, log = StereoVO(K, baseline).run(zip(grey_frames(files.images), grey_frames(right)), progress=True)
        write_kitti_poses(out / f"{name}.txt", poses)
        with open(out / f"{name}_log.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(log[0]))
            w.writeheader()
            w.writerows(log)
        bad = sum(1 for r in log if not str(r["state"]).startswith(("ok", "init")))
        label = " (scale from ground truth: diagnosis only)" if args.scale == "gt" and args.method == "mono" else ""
        print(f"{args.method} {name}: {len(poses)} poses, {bad} frames flagged{label} -> {out / (name + '.txt')}")
    return 0
