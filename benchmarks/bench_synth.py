"""``clvo synth`` throughput: frames per second at 192x640 and at the demo size, 1 and 2 worker
processes, PNG writing included; a replay on sloping ground against the same poses on flat ground
(the rays' Newton steps on the slope); and peak memory against sequence length (it must stay flat).

Run: .venv/bin/python benchmarks/bench_synth.py
"""

import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402

from clvo.synth import SynthConfig, generate_dataset  # noqa: E402

TARGET_PER_CORE = 25.0
PEAK = """
import json, resource, sys, tempfile
from clvo.synth import SynthConfig, generate_dataset
n = int(sys.argv[1])
with tempfile.TemporaryDirectory() as d:
    generate_dataset(d, SynthConfig(sequences=["00"], frames=n, height=192, width=640), progress=False)
print(json.dumps(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))
"""


def fps(config: SynthConfig, workers: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        m = generate_dataset(d, config, workers=workers, progress=False)
        dt = time.perf_counter() - t0
    return sum(s["frames"] for s in m["sequences"].values()) / dt


def render_only_fps(h: int, w: int, n: int = 100) -> float:
    """Rendering and photometric effects only: no PNG encoding, no file system."""
    from clvo.synth.generate import SequenceRenderer, occluder_at

    seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=n, height=h, width=w), 0, n, Path("unused"))
    t0 = time.perf_counter()
    for k in range(n):
        rgb, _ = seq.renderer.render(seq.path.poses[k], occluder_at(seq.path, k))
        seq.photo.apply(rgb, k)
    return n / (time.perf_counter() - t0)


def replay_fps(n: int = 60) -> tuple[float, float] | None:
    """Rendering only, 192x640: a replay of KITTI 02's first ``n`` poses (grades of 7-9 %) on its
    sloping ground, and the same poses with their heights set to zero (a flat world, the ground met
    in one step); None without the shared pose files."""
    from clvo.io import read_kitti_poses, write_kitti_poses
    from clvo.synth.generate import SequenceRenderer

    src = Path(__file__).resolve().parents[2] / "shared" / "data" / "kitti_poses" / "02.txt"
    if not src.is_file():
        return None
    out = []
    with tempfile.TemporaryDirectory() as d:
        for flat in (False, True):
            poses = read_kitti_poses(src).poses[40 : 40 + n].copy()
            if flat:
                poses[:, 1, 3] = 0.0
            f = write_kitti_poses(Path(d) / f"{flat}.txt", poses)
            seq = SequenceRenderer(SynthConfig(sequences=["00"], frames=n, height=192, width=640, motion=f"replay:{f}"), 0, n, Path("unused"))
            assert seq.world.flat == flat
            t0 = time.perf_counter()
            for k in range(n):
                seq.renderer.render(seq.path.poses[k])
            out.append(n / (time.perf_counter() - t0))
    return out[0], out[1]


def main():
    rows = []
    base = SynthConfig(sequences=["00", "01"], frames=100)
    for label, h, w in (("192x640 (paper input)", 192, 640), ("128x384 (demo)", 128, 384)):
        cfg = dataclasses.replace(base, height=h, width=w)
        one = fps(cfg, 1)
        two = fps(cfg, 2)
        rows.append([label, "1", f"{one:.1f}", f"{one:.1f}", "1.00"])
        r = render_only_fps(h, w)
        rows.append([label + ", render only (no PNG)", "1", f"{r:.1f}", f"{r:.1f}", f"{r / one:.2f}"])
        rows.append([label, "2", f"{two:.1f}", f"{two / 2:.1f}", f"{two / one:.2f}"])
        if h == 192:
            extra = dataclasses.replace(cfg, depth=True, flow=True, stereo=True)
            e = fps(extra, 1)
            rows.append([label + " + stereo, depth, flow", "1", f"{e:.1f}", f"{e:.1f}", f"{e / one:.2f}"])
    print_table("clvo synth, 2 sequences x 100 frames, PNGs written (frames/s)", ["size", "workers", "frames/s", "per core", "x 1 worker"], rows)
    worst = min(float(rows[0][3]), float(rows[2][3]))
    print(f"target: at least {TARGET_PER_CORE} frames/s per core at 192x640 with PNGs: {'met' if worst >= TARGET_PER_CORE else 'NOT met'} ({worst:.1f})")

    slope = replay_fps()
    if slope is None:
        print("../shared/data/kitti_poses is absent: the sloping replay is skipped")
    else:
        sloping, flat = slope
        print_table("Rendering a replay of KITTI 02's frames 40-99, 192x640, no PNG (frames/s)", ["ground", "frames/s", "x flat"],
                    [["flat (the same poses at height 0)", f"{flat:.1f}", "1.00"], ["sloping (the replay)", f"{sloping:.1f}", f"{sloping / flat:.2f}"]])

    mem = []
    for n in (50, 400):
        out = subprocess.run([sys.executable, "-c", PEAK, str(n)], capture_output=True, text=True, check=True).stdout
        mem.append([str(n), f"{json.loads(out):.0f}"])
    print_table("Peak resident memory of one process rendering one 192x640 sequence (MB)", ["frames", "peak MB"], mem)


if __name__ == "__main__":
    main()
