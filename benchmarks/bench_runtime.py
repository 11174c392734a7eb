"""Streaming inference on this CPU, PyTorch against ONNX Runtime side by side in one run: pairs a
second of ``model.step`` and of the exported step graph (``clvo export``) for tiny CL-VO at its
own 64x192 and at 192x640, and full CL-VO at 192x640 (the paper's), with the largest pose
difference between the two and this machine's measured matmul peak beside them.

Run: .venv/bin/python benchmarks/bench_runtime.py [--quick]   (--quick: tiny only)
"""

import argparse
import sys
import tempfile
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from bench_models import peak_gflops  # noqa: E402

from clvo.inference import OnnxVO, export_onnx  # noqa: E402
from clvo.models import build_model, model_config  # noqa: E402


def pairs_per_second(vo, frames, repeat: int = 2) -> float:
    """Best of ``repeat`` streams of ``frames`` (the first frame gives no pose)."""
    best = float("inf")
    for _ in range(repeat + 1):  # the first stream warms up
        vo.reset()
        vo.step(frames[0])
        t0 = time.perf_counter()
        for f in frames[1:]:
            vo.step(f)
        best = min(best, time.perf_counter() - t0)
    return (len(frames) - 1) / best


def stream_poses(vo, frames) -> torch.Tensor:
    vo.reset()
    return torch.cat([p for p in (vo.step(f) for f in frames) if p is not None])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="tiny CL-VO only")
    args = ap.parse_args()
    torch.manual_seed(0)
    mm, _ = peak_gflops()
    print(f"\nmeasured peak: float32 matmul 2048^2 {mm:.1f} GFLOP/s ({torch.get_num_threads()} threads)")
    cases = [("tiny", 64, 192, 16), ("tiny", 192, 640, 8)] + ([] if args.quick else [("full", 192, 640, 5)])
    rows = []
    for size, h, w, n in cases:
        model = build_model(model_config("clvo", size, height=h, width=w)).eval()
        frames = [torch.rand(1, 3, h, w) - 0.5 for _ in range(n)]
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            vo = OnnxVO(export_onnx(model, Path(tmp) / "m.onnx", {}))
            export_s = time.perf_counter() - t0
        torch_rate, ort_rate = pairs_per_second(model, frames), pairs_per_second(vo, frames)
        diff = (stream_poses(model, frames) - stream_poses(vo, frames)).abs().max().item()
        params = sum(p.numel() for p in model.parameters()) / 1e6
        rows.append([f"clvo {size} {h}x{w}", f"{params:.1f}", f"{torch_rate:.2f}", f"{ort_rate:.2f}", f"{ort_rate / torch_rate:.2f}x",
                     f"{diff:.1e}", f"{export_s:.0f}"])
        model = vo = None
    print_table(f"Streaming inference, pairs/s (batch 1, {torch.get_num_threads()} threads, matmul peak {mm:.0f} GFLOP/s)",
                ["model", "params (M)", "PyTorch", "ONNX Runtime", "ratio", "max pose diff", "export s"], rows)


if __name__ == "__main__":
    main()
