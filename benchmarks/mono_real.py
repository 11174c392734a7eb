"""VISO2-M-like where the real-images issue measures it: the shared real KITTI clips
(``../shared/data/kitti_mini``, 51 frames of 06 and 01) and renders that replay the first 160
frames of KITTI 00-10 (``clvo synth --preset kitti-like --motion replay:``) at KITTI's frame size
(384x1216, the nearest multiple of 64 to its 370x1226; at 192x640 the tracks' noise doubles and the
road's pixels quarter, which measures the rendering more than the method). Each row twice: scale
from the camera height (the method) and from the ground truth (a diagnosis: what is left is the
rotation's and the translation direction's error), and with the road read as the car's tangent
plane in one pass (the baseline of the road ahead). Sequences 00 01 02 08 09 are KITTI's
training sequences, on which the method may be developed; the others are test sequences.

Run: .venv/bin/python benchmarks/mono_real.py [--replays runs/mono-replays] [--frames 160] [--size 384x1216] [--windows]
(rendering the eleven replays once takes about 15 minutes on one core; replays rendered before the
renderer's ground followed slopes smoothly, whose manifest has no ``steepest_grade``, are named: delete
them to render them again)
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
TRAIN = {"00", "01", "02", "08", "09"}

sys.path.insert(0, str(Path(__file__).parent))
from _timing import matmul_peak_gflops, print_table  # noqa: E402

from clvo.synth.motion import MAX_ROAD_GRADE  # noqa: E402


def score(root: Path, name: str, scale: str, plane: bool = False) -> dict:
    """``plane``: the road read as the car's tangent plane in one pass (``road_ahead`` off), the baseline
    of the road ahead."""
    from dataclasses import replace

    from clvo.baselines.sequence import flagged_frames, mono_config, run_baseline
    from clvo.evaluation import ate
    from clvo.evaluation.absolute import path_length_ratio
    from clvo.evaluation.kitti_devkit import trajectory_distances
    from clvo.io import read_kitti_poses

    t0 = time.perf_counter()
    config = replace(mono_config(1.65, scale), road_ahead=not plane)
    poses, log = run_baseline("mono", root, name, scale=scale, config=config)
    gt = read_kitti_poses(root / "poses" / f"{name}.txt").poses[: len(poses)]
    path = float(trajectory_distances(gt, "float64")[-1])
    return {"ate": ate(gt, poses, "sim3")[0], "ratio": path_length_ratio(gt, poses), "path": path, "flagged": flagged_frames(log),
            "frames": len(poses), "s": time.perf_counter() - t0}


def steepest(root: Path, name: str) -> float | None:
    """The replay's steepest grade as ``clvo synth`` recorded it (None for real clips and older renders)."""
    import json

    manifest = root / "manifest.json"
    if not manifest.is_file():
        return None
    seq = json.loads(manifest.read_text())["sequences"].get(name, {})
    return seq.get("steepest_grade", {}).get("grade")


def render_replays(out: Path, frames: int, size: str) -> list[tuple[Path, str]]:
    from clvo.cli.main import main

    done = []
    for n in (f"{i:02d}" for i in range(11)):
        poses = SHARED / "kitti_poses" / f"{n}.txt"
        if not poses.exists():
            continue
        root = out / n
        if not (root / "poses" / f"{n}.txt").exists():
            assert main(["synth", "--preset", "kitti-like", "--sequences", n, "--frames", str(frames), "--size", size, "--motion", f"replay:{poses}",
                         "--out", str(root), "--no-progress", "--overwrite"]) == 0
        done.append((root, n))
    return done


def render_windows(out: Path, frames: int, size: str) -> list[tuple[Path, str, str]]:
    """Development replays beyond the first frames: in each training sequence, ``frames`` poses from
    a third and from two thirds of the way in (the poses made relative to the window's first), so
    that the method is developed on more of KITTI's training motion than its starts."""
    from clvo.cli.main import main
    from clvo.io import read_kitti_poses, write_kitti_poses

    done = []
    for n in sorted(TRAIN):
        src = SHARED / "kitti_poses" / f"{n}.txt"
        if not src.exists():
            continue
        poses = read_kitti_poses(src).poses
        for start in (len(poses) // 3, 2 * len(poses) // 3):
            root, label = out / f"{n}_{start}", f"{n}@{start}"
            if not (root / "poses" / f"{n}.txt").exists():
                window = np.linalg.inv(poses[start]) @ poses[start : start + frames]
                write_kitti_poses(out / f"{n}_{start}.txt", window)
                assert main(["synth", "--preset", "kitti-like", "--sequences", n, "--frames", str(frames), "--size", size,
                             "--motion", f"replay:{out / f'{n}_{start}.txt'}", "--out", str(root), "--no-progress", "--overwrite"]) == 0
            done.append((root, n, label))
    return done


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replays", default=None, help="where the replays are rendered (once; default runs/mono-replays-SIZE)")
    ap.add_argument("--frames", type=int, default=160)
    ap.add_argument("--size", default="384x1216", help="HEIGHTxWIDTH of the replays")
    ap.add_argument("--windows", action="store_true", help="also replay the training sequences from a third and two thirds of the way in")
    ap.add_argument("--only-windows", action="store_true", help="only those development windows")
    args = ap.parse_args()
    jobs = []
    if (SHARED / "kitti_mini").is_dir():
        jobs += [("real clip", SHARED / "kitti_mini", n) for n in ("06", "01")]
    else:
        print(f"{SHARED / 'kitti_mini'} is absent: the real clips are skipped")
    replays = Path(args.replays or ROOT / "runs" / f"mono-replays-{args.size}")
    if args.only_windows:
        jobs = []
    else:
        jobs += [("replay", root, n) for root, n in render_replays(replays, args.frames, args.size)]
    if args.windows or args.only_windows:
        jobs += [("window", root, n, label) for root, n, label in render_windows(replays / "windows", args.frames, args.size)]
    rows, measured, no_road = [], [], []
    for kind, root, n, *label in jobs:
        n_label = label[0] if label else n
        h, g, p = score(root, n, "height"), score(root, n, "gt"), score(root, n, "height", plane=True)
        measured.append((h, p))
        ratio = "-" if h["ratio"] is None else f"{h['ratio']:.3f}"
        grade = steepest(root, n)
        if kind == "replay" and grade is None:
            print(f"{root} was rendered before slopes were smooth (terraces of 1 m on every grade): delete it to render it again")
        if grade is not None and grade > MAX_ROAD_GRADE:
            no_road.append(f"{kind} {n_label}")
        rows.append([f"{kind} {n_label}", "train" if n in TRAIN else "test", str(h["frames"]), f"{h['path']:.1f}", "-" if grade is None else f"{grade:.2f}",
                     f"{h['ate']:.3f}", ratio, str(h["flagged"]), f"{g['ate']:.3f}", f"{h['s']:.1f}",
                     f"{p['ate']:.3f} / {'-' if p['ratio'] is None else format(p['ratio'], '.3f')}", f"{p['s']:.1f}"])
    print_table("VISO2-M-like: ATE after Sim(3) and path-length ratio (goal: ATE <= 1.0 m, ratio 0.85-1.18)",
                ["sequence", "KITTI split", "frames", "path m", "steepest grade", "ATE m", "ratio", "flagged", "ATE m, gt scale", "s",
                 "the plane: ATE m / ratio", "s"], rows)
    # the goal on the numbers as the table shows them
    ok = [h["ratio"] is not None and round(h["ate"], 3) <= 1.0 and 0.85 <= round(h["ratio"], 3) <= 1.18 for h, _ in measured]
    median_h, median_p = (np.median([x["ate"] for x in col]) for col in zip(*measured))
    time_ratio = sum(h["s"] for h, _ in measured) / sum(p["s"] for _, p in measured)
    print(f"\n{sum(ok)} of {len(rows)} rows meet the goal; median ATE {median_h:.3f} m (the plane: {median_p:.3f}); "
          f"the road ahead takes {time_ratio:.2f}x the plane's time")
    print(f"float32 matmul peak: {matmul_peak_gflops():.0f} GFLOP/s")
    for name in no_road:
        print(f"{name}: its ground truth climbs or falls more than {MAX_ROAD_GRADE} m a metre (steepest grade), so the replay renders a ramp "
              "no road has: that row measures the ground truth's height drift, not the method")


if __name__ == "__main__":
    main()
