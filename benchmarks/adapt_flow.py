"""What ``clvo adapt``'s cascade stage does to the flow: the shipped model's FlowNet2-CS flow on each
clip before and after the cascade adapts on that clip's own frames (census loss, no labels),
beside OpenCV DIS and Farneback on the same frames, scored without labels (photometric and census
error after warping, forward-backward consistency: ``clvo flow-eval --unlabeled``'s measures) at
the model's input size. By default the shared real KITTI clips (06, 01); ``--data`` a rendered
root of validation replays (``adapt_validation.py``'s) to see the same on data a choice may use.

Run: .venv/bin/python benchmarks/adapt_flow.py [--set cascade_steps=200 ...] [--data runs/adapt-val --sequences 00 02]
(about 1-2 min a clip here)
"""

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "kitti_mini"
sys.path.insert(0, str(Path(__file__).parent))
from _timing import matmul_peak_gflops, print_table  # noqa: E402


def scores(grey: np.ndarray, fw: np.ndarray, bw: np.ndarray) -> dict:
    """Label-free errors of forward and backward flows (P, H, W, 2) of grey frames (P+1, H, W), summed over pairs."""
    from clvo.evaluation.flow import unlabeled_errors_of_pairs

    return unlabeled_errors_of_pairs(grey[:-1], grey[1:], fw, bw)


def cascade_flows(model, x) -> tuple[np.ndarray, np.ndarray]:
    """The model's FlowNet2-CS flow, forwards and backwards, of consecutive normalised frames (N, 3, H, W)."""
    import torch

    with torch.no_grad():
        fw = model.cascade_flow(torch.cat([x[:-1], x[1:]], 1))
        bw = model.cascade_flow(torch.cat([x[1:], x[:-1]], 1))
    return fw.permute(0, 2, 3, 1).numpy(), bw.permute(0, 2, 3, 1).numpy()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    ap.add_argument("--data", default=str(REAL), help="a KITTI-layout root")
    ap.add_argument("--sequences", nargs="*", default=None, help="default: 06 01 of the shared clips, else every sequence of --data")
    ap.add_argument("--frames", type=int, default=0, help="the first N frames of each (0: all)")
    ap.add_argument("--set", nargs="*", default=["cascade_steps=200"], help="cascade settings, KEY=VALUE[,KEY=VALUE...]")
    args = ap.parse_args()
    import cv2

    from clvo.adaptation.adapt import load_frames
    from clvo.adaptation.cascade import adapt_cascade
    from clvo.adaptation.config import config_from_overrides
    from clvo.baselines.optical_flow import CLASSICAL
    from clvo.evaluation.flow import UNLABELED_SUMS, finish_unlabeled
    from clvo.recordings.readers import read_kitti

    data = Path(args.data)
    if not data.is_dir():
        sys.exit(f"{data} is missing (the shared real clips are in ../shared/data/kitti_mini)")
    names = args.sequences or (["06", "01"] if data.resolve() == REAL.resolve() else
                               sorted({p.parent.name for p in [*data.glob("*/sequences/*/image_*"), *data.glob("sequences/*/image_*")]}))
    if not names:
        sys.exit(f"{data}: no sequences/NN/image_* (a KITTI-layout root, or a folder of them)")
    peak = matmul_peak_gflops()
    total: dict[str, dict] = {}
    wall: dict[str, float] = {}

    def add(name, errors):
        t = total.setdefault(name, dict.fromkeys(UNLABELED_SUMS, 0))
        for k in UNLABELED_SUMS:
            t[k] += errors[k]

    for n in names:
        root = data / n if (data / n / "sequences").is_dir() else data
        rec = read_kitti(root, n, "auto")
        d = load_frames(args.checkpoint, rec, config_from_overrides([]))
        frames = d["frames"][: args.frames or None]
        grey = np.stack([cv2.cvtColor(np.ascontiguousarray(f), cv2.COLOR_RGB2GRAY) for f in frames])
        x = d["normalizer"](frames)
        add("cascade (FlowNet2-CS), as shipped", scores(grey, *cascade_flows(d["model"], x)))
        for s in args.set:
            m = copy.deepcopy(d["model"])
            t = time.perf_counter()
            adapt_cascade(m, frames, d["normalizer"], config_from_overrides([kv for kv in s.split(",") if kv]), progress=False)
            row = f"cascade after adapting on the clip: {s}"
            wall[row] = wall.get(row, 0.0) + time.perf_counter() - t
            add(row, scores(grey, *cascade_flows(m, x)))
        for name, fn in CLASSICAL.items():
            fw = np.stack([fn(a, b) for a, b in zip(frames[:-1], frames[1:])])
            bw = np.stack([fn(b, a) for a, b in zip(frames[:-1], frames[1:])])
            add(f"OpenCV {name}", scores(grey, fw, bw))
        print(f"{n}: {len(frames)} frames", flush=True)
    rows = []
    for name, sums in total.items():
        m = finish_unlabeled(sums)
        rows.append([name, f"{m['photometric']:.4f}", f"{m['census']:.4f}", f"{100 * m['fb_consistent']:.1f} %",
                     f"{wall[name] / len(names):.0f} s" if name in wall else ""])
    print_table(f"flow on {data.name} {' '.join(names)} at the model's input size, no labels (float32 matmul peak {peak:.0f} GFLOP/s)",
                ["flow", "photometric error", "census error", "forward-backward consistent", "adaptation a clip"], rows)


if __name__ == "__main__":
    main()
