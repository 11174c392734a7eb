"""ORB-SLAM3 monocular as a real peer, through the ``pyorbslam3`` package (GPL-3.0: the ``peers``
extra, used only from here, never imported by clvo).

For each sequence it builds a DBoW2 vocabulary from *other* sequences' images (ORB-SLAM3's
``ORBvoc.txt`` cannot be downloaded here; see ``orb_vocabulary.py``), writes ORB-SLAM3 settings
for the sequence's camera, feeds the frames at the sequence's frame rate (unpaced, on two cores,
tracking is sometimes lost), and writes each frame's ``pose_wc`` as KITTI's 13-column variant
(frame index + 12 numbers; frames without a pose are gaps, and are reported), plus a per-frame
log. Monocular scale is arbitrary: evaluate with ``clvo metrics --protocol kitti-odom-eval
--align 7dof``, which aligns Sim(3) first.

Run: .venv/bin/pip install -e '.[dev,peers]'
     .venv/bin/python benchmarks/peers/run_orbslam3.py --data ROOT --sequences 00 01 --out DIR
"""

import argparse
import csv
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from orb_vocabulary import build, orb_descriptors, write  # noqa: E402

from clvo.io import read_kitti_calib, read_kitti_times, write_kitti_poses  # noqa: E402
from clvo.recordings.readers.kitti import find_sequence  # noqa: E402
from clvo.recordings.recording import image_files  # noqa: E402

SETTINGS = """%YAML:1.0
File.version: "1.0"
Camera.type: "PinHole"
Camera1.fx: {fx}
Camera1.fy: {fy}
Camera1.cx: {cx}
Camera1.cy: {cy}
Camera1.k1: 0.0
Camera1.k2: 0.0
Camera1.p1: 0.0
Camera1.p2: 0.0
Camera.width: {w}
Camera.height: {h}
Camera.fps: {fps}
Camera.RGB: 1
ORBextractor.nFeatures: 2000
ORBextractor.scaleFactor: 1.2
ORBextractor.nLevels: 8
ORBextractor.iniThFAST: 20
ORBextractor.minThFAST: 7
Viewer.KeyFrameSize: 0.1
Viewer.KeyFrameLineWidth: 1.0
Viewer.GraphLineWidth: 1.0
Viewer.PointSize: 2.0
Viewer.CameraSize: 0.15
Viewer.CameraLineWidth: 2.0
Viewer.ViewpointX: 0.0
Viewer.ViewpointY: -10.0
Viewer.ViewpointZ: -0.1
Viewer.ViewpointF: 2000.0
"""


def run_sequence(root: Path, name: str, others: list[str], out: Path, pace: bool = True) -> dict:
    import pyorbslam3 as pos

    seq = root / "sequences" / name
    cam = "image_2" if (seq / "image_2").is_dir() else "image_0"
    files = find_sequence(root, name, cam, need_poses=False).images
    vocab = out / f"vocab_without_{name}.txt"
    if not vocab.exists():
        imgs = [f for o in others for f in image_files(root / "sequences" / o / cam)[::2]]
        write(build(orb_descriptors(imgs)), vocab, 10, 6)
    K = read_kitti_calib(seq / "calib.txt")["P2" if cam == "image_2" else "P0"][:, :3]
    h, w = cv2.imread(str(files[0]), cv2.IMREAD_GRAYSCALE).shape
    stamps = read_kitti_times(seq / "times.txt") if (seq / "times.txt").exists() else np.arange(len(files)) * 0.1
    fps = 1.0 / max(np.median(np.diff(stamps)), 1e-3)
    settings = out / f"settings_{name}.yaml"
    settings.write_text(SETTINGS.format(fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2], w=w, h=h, fps=round(fps)))
    slam = pos.Slam(str(vocab), str(settings), pos.Sensor.MONOCULAR)
    ids, poses, log = [], [], []
    t_start = time.perf_counter()
    for k, f in enumerate(files):
        if pace:
            wait = t_start + stamps[k] - stamps[0] - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        img = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        t0 = time.perf_counter()
        r = slam.track_monocular(img, float(stamps[k]))
        dt = time.perf_counter() - t0
        if r.pose_valid:
            ids.append(k)
            poses.append(np.asarray(r.pose_wc, dtype=np.float64))
        log.append({"frame": k, "tracked_points": r.num_tracked_points, "state": str(r.state).split(".")[-1], "pose": int(r.pose_valid), "time_s": dt})
    slam.shutdown()
    if poses:
        write_kitti_poses(out / f"{name}.txt", np.stack(poses), frame_ids=np.array(ids))
    with open(out / f"{name}_log.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(log[0]))
        wr.writeheader()
        wr.writerows(log)
    return {"frames": len(files), "with_pose": len(ids), "gaps": len(files) - len(ids), "mean_track_s": float(np.mean([r["time_s"] for r in log]))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--sequences", nargs="+", required=True)
    ap.add_argument("--vocab-from", nargs="+", help="sequences to build the vocabulary from (default: the other ones given)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--no-pace", action="store_true", help="feed frames as fast as possible")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.sequences:
        others = args.vocab_from or [s for s in args.sequences if s != name]
        if not others:
            sys.exit("the vocabulary must come from other sequences: give --vocab-from or more than one sequence")
        r = run_sequence(Path(args.data), name, others, out, pace=not args.no_pace)
        print(f"ORB-SLAM3 mono {name}: {r['with_pose']}/{r['frames']} frames with a pose, {r['gaps']} gaps written as missing lines, "
              f"{r['mean_track_s'] * 1e3:.1f} ms per frame -> {out / (name + '.txt')}")


if __name__ == "__main__":
    main()
