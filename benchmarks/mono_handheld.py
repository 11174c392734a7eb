"""VISO2-M-like off the road: a helmet camera walking (clvo's walk, 30 Hz, from rest, a yaw sweep
of 20-30 degrees) and a handheld pan on the spot (yaw 25 degrees at 0.5 Hz, pitch 5 degrees, no
translation), rendered at 384x512. Each row with the five-point pipeline alone
(``rotation_from_tracks=False``: what clvo did before) and with the rotation from the tracks on
frames without parallax; the walks also with ``ground="none"`` (up to scale, for a camera that
sees no road) beside the road at the walk's 1.70 m. Walk 00 is where the change was developed;
walks 01-02 and the pans were only measured.

Run: .venv/bin/python benchmarks/mono_handheld.py [--out runs/mono-handheld] [--frames 240]
(about 8 minutes on one core, rendering included)
"""

import argparse
import collections
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def pan(n: int, seed: int, size: tuple[int, int]):
    """Grey frames, poses and intrinsics of a camera turning on the spot in a walk's corridor."""
    from clvo.geometry.np_se3 import euler_matrix, homogeneous, rot_y
    from clvo.synth import SynthConfig
    from clvo.synth.generate import SequenceRenderer

    seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=n, height=size[0], width=size[1], seed=seed, motion="walk"), 0, n, Path("unused"))
    t = np.arange(n) / 30
    R = rot_y(np.radians(25) * np.sin(np.pi * t)) @ euler_matrix("xz", np.stack([np.radians(5) * np.sin(0.6 * np.pi * t), 0 * t], 1))
    poses = seq.path.poses[0] @ homogeneous(R, np.zeros((n, 3)))
    return [cv2.cvtColor(seq.photo.apply(seq.renderer.render(T)[0], k), cv2.COLOR_RGB2GRAY) for k, T in enumerate(poses)], poses, seq.camera.K


WALKS = ("00", "01", "02")


def walk(out: Path, name: str, frames: int, size: str):
    """Grey frames, poses and intrinsics of walk ``name``; the three walks are rendered once, in one
    call (a sequence's world and path are drawn from its place in ``--sequences``: rendered one at a
    time, each would be the first, and the three walks one walk)."""
    from clvo.cli.main import main
    from clvo.recordings.convert import FramePipeline
    from clvo.recordings.readers import read_kitti

    if not all((out / "poses" / f"{n}.txt").exists() for n in WALKS):
        assert main(["synth", "--preset", "walk", "--sequences", *WALKS, "--frames", str(frames), "--size", size, "--out", str(out),
                     "--no-progress", "--overwrite", "--workers", "2"]) == 0
    rec = read_kitti(out, name, "image_2", need_poses=True)
    left = FramePipeline(rec.camera, rec.crop)
    return list(left.grey(rec.frames)), rec.poses, left.camera.K


def score(frames, gt, K, cfg) -> list[str]:
    from scipy.spatial.transform import Rotation

    from clvo.baselines import MonoVO
    from clvo.evaluation import ate

    t0 = time.perf_counter()
    est, log = MonoVO(K, cfg).run(frames)
    fps = len(frames) / (time.perf_counter() - t0)
    rel_g, rel_e = np.linalg.inv(gt[:-1]) @ gt[1:], np.linalg.inv(est[:-1]) @ est[1:]
    err = np.degrees(Rotation.from_matrix(np.swapaxes(rel_e[:, :3, :3], 1, 2) @ rel_g[:, :3, :3]).magnitude())
    motion = np.degrees(Rotation.from_matrix(rel_g[:, :3, :3]).magnitude())
    states = collections.Counter(str(r["state"]) for r in log)
    path = float(np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1).sum())
    ate_s = f"{ate(gt, est, 'sim3')[0]:.3f}" if path > 0.1 else "-"
    return [f"{np.sqrt(np.mean(err**2)):.3f}", f"{np.sqrt(np.mean(motion**2)):.3f}", ate_s, f"{path:.1f}",
            str(states["few_inliers"] + states["no_essential"]), str(states["rotation_only"]), f"{fps:.1f}"]


def main() -> None:
    from clvo.baselines.mono import MonoConfig
    from clvo.baselines.sequence import mono_config

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "runs" / "mono-handheld"), help="where the walks are rendered (once)")
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--size", default="384x512")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    road = dict(camera_height=1.70, frame_dt=1 / 30)
    rows = []
    jobs = [(f"walk {n}", walk(Path(args.out), n, args.frames, args.size), True) for n in WALKS]
    jobs += [(f"pan seed {s}", pan(90, s, size), False) for s in (0, 1)]
    for label, (frames, gt, K), has_road in jobs:
        variants = [("five-point only, road 1.70 m", MonoConfig(rotation_from_tracks=False, **road)), ("road 1.70 m", MonoConfig(**road))] if has_road else []
        none = mono_config(None)
        variants += [("five-point only, ground none", MonoConfig(ground="none", prior_turn_deg=0.0, flip_backward=False, rotation_from_tracks=False)),
                     ("ground none (up to scale)", none)]
        for name, cfg in variants:
            rows.append([label, name, *score(frames, gt, K, cfg)])
            print(" | ".join(rows[-1]), flush=True)
    print_table("VISO2-M-like on a walking and a turning camera (384x512, 30 Hz)",
                ["sequence", "variant", "rot err deg/frame (RMSE)", "motion deg/frame (RMS)", "ATE Sim3 m", "path m",
                 "few inliers", "rotation only", "frames/s"], rows)


if __name__ == "__main__":
    main()
