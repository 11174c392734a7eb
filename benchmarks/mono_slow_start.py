"""VISO2-M-like's slow-start settings checked on KITTI's training motion only: renders that replay
the first 160 poses of training sequences 00 01 02 08 09 and 160 poses from a third and two thirds
of the way into each (``benchmarks/mono_real.py``'s replays and windows, the same folders), with
the settings as shipped against the reference frame's wait for parallax (``key_parallax_px``) and
the acceleration allowance of the scale gate (``max_accel``) turned off, alone and together. (The
third slow-start change, a scale history that starts only from three agreeing scales, is code,
not a setting, and stays on in every row.) Those settings were first developed on a replay of
KITTI 07, a test sequence of the kitti plan; this is their check on training data.

Run: .venv/bin/python benchmarks/mono_slow_start.py [--replays runs/mono-replays-384x1216]
"""

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from mono_real import SHARED, TRAIN, render_windows  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {"as shipped": {}, "no parallax wait": {"key_parallax_px": 0.0}, "no accel allowance": {"max_accel": 0.0},
            "neither": {"key_parallax_px": 0.0, "max_accel": 0.0}}


def render_starts(out: Path, frames: int, size: str) -> list[tuple[Path, str, str]]:
    from clvo.cli.main import main

    done = []
    for n in sorted(TRAIN):
        poses, root = SHARED / "kitti_poses" / f"{n}.txt", out / n
        if not (root / "poses" / f"{n}.txt").exists():
            assert main(["synth", "--preset", "kitti-like", "--sequences", n, "--frames", str(frames), "--size", size, "--motion", f"replay:{poses}",
                         "--out", str(root), "--no-progress", "--overwrite"]) == 0
        done.append((root, n, f"{n}@0"))
    return done


def score(root: Path, name: str, overrides: dict) -> tuple[float, float | None]:
    from clvo.baselines.mono import MonoVO
    from clvo.baselines.sequence import baseline_camera, mono_config
    from clvo.evaluation import ate
    from clvo.evaluation.absolute import path_length_ratio
    from clvo.io import read_kitti_poses
    from clvo.recordings.convert import FramePipeline
    from clvo.recordings.readers import read_kitti

    rec = read_kitti(root, name, baseline_camera(root, name), need_poses=False)
    left = FramePipeline(rec.camera, rec.crop)
    poses, _ = MonoVO(left.camera.K, replace(mono_config(1.65), **overrides)).run(left.grey(rec.frames), None, total=len(rec))
    gt = read_kitti_poses(root / "poses" / f"{name}.txt").poses[: len(poses)]
    return ate(gt, poses, "sim3")[0], path_length_ratio(gt, poses)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replays", default=str(ROOT / "runs" / "mono-replays-384x1216"))
    ap.add_argument("--frames", type=int, default=160)
    ap.add_argument("--size", default="384x1216")
    args = ap.parse_args()
    if not (SHARED / "kitti_poses").is_dir():
        sys.exit(f"{SHARED / 'kitti_poses'} is absent: the replays follow KITTI's ground-truth poses")
    replays = Path(args.replays)
    t0 = time.perf_counter()
    jobs = render_starts(replays, args.frames, args.size) + [(r, n, label) for r, n, label in render_windows(replays / "windows", args.frames, args.size)]
    print(f"{len(jobs)} training replays ready in {time.perf_counter() - t0:.0f} s")
    ates = {v: [] for v in VARIANTS}
    rows = []
    for root, n, label in jobs:
        row = [label]
        for v, o in VARIANTS.items():
            a, r = score(root, n, o)
            ates[v].append(a)
            row.append(f"{a:.3f} / {'-' if r is None else f'{r:.3f}'}")
        rows.append(row)
    rows.append(["mean ATE m"] + [f"{np.mean(ates[v]):.3f}" for v in VARIANTS])
    rows.append(["median ATE m"] + [f"{np.median(ates[v]):.3f}" for v in VARIANTS])
    rows.append(["replays with the lowest ATE"] + [str(sum(ates[v][i] == min(ates[w][i] for w in VARIANTS) for i in range(len(jobs)))) for v in VARIANTS])
    print_table("VISO2-M-like slow start on KITTI's training motion: ATE after Sim(3) m / path-length ratio", ["replay", *VARIANTS], rows)


if __name__ == "__main__":
    main()
