"""CL-VO at the paper's size: for 192x640 (the paper's input) and 384x1280 (KITTI's 1241x376 rounded
up to multiples of 64), with the cascade frozen and fine-tuned, in float32 and bf16 autocast:
parameters, bytes saved for backward (per pair, and once a forward: bf16's weight copies), peak
memory of a training step of one batch, the memory a training step of the KITTI plan's batch
needs (estimated from those), forward and forward + backward time per pair, with this machine's
measured matmul peak beside them. Each case runs in a fresh process, so that its peak memory is
its own.

Run: .venv/bin/python benchmarks/bench_full_size.py [--device cuda] [--sizes 192x640 384x1280] [--batch 1 --pairs 1]
"""

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402

PLAN_PAIRS = 4 * 9  # configs/clvo_kitti.yaml: batch 4 of up to 10 frames


def saved_bytes(model, x, autocast) -> int:
    """Bytes of the distinct tensors autograd keeps for backward, parameters excluded."""
    params = {p.data_ptr() for p in model.parameters()}
    seen = {}

    def pack(t):
        if t.data_ptr() not in params:
            seen[(t.data_ptr(), t.dtype, tuple(t.shape))] = t.numel() * t.element_size()
        return t

    with torch.autograd.graph.saved_tensors_hooks(pack, lambda t: t), autocast():
        model(x).sum()
    return sum(seen.values())


def run_case(size: str, frozen: bool, dtype: str, device: str, batch: int, pairs: int) -> dict:
    from clvo.models import build_model, model_config

    h, w = (int(v) for v in size.split("x"))
    torch.manual_seed(0)
    dev = torch.device(device)
    model = build_model(model_config("clvo", "full", height=h, width=w, freeze_flow=frozen)).to(dev).train()
    x = torch.randn(batch, pairs + 1, 3, h, w, device=dev) * 0.3
    n = batch * pairs

    def autocast():
        return torch.autocast(dev.type, dtype=torch.bfloat16, enabled=dtype == "bf16")

    def sync():
        if dev.type == "cuda":
            torch.cuda.synchronize()

    def timed(fn, repeat=2):
        fn()
        sync()
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            sync()
            best = min(best, time.perf_counter() - t0)
        return best

    def train_step():
        model.zero_grad(set_to_none=True)
        with autocast():
            loss = model(x).float().square().mean()
        loss.backward()

    probe = torch.randn(1, 3, 3, h, w, device=dev) * 0.3  # one pair, then two: per pair, and what a forward keeps once
    one, two = saved_bytes(model, probe[:, :2], autocast), saved_bytes(model, probe, autocast)
    per_pair, fixed = two - one, 2 * one - two
    if dev.type == "cuda":
        torch.cuda.reset_peak_memory_stats()
    t_train = timed(train_step)
    with torch.no_grad(), autocast():
        t_fwd = timed(lambda: model(x))
    peak = torch.cuda.max_memory_allocated() if dev.type == "cuda" else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    trainable = sum(p.numel() for p in model.parameters() if p.requires_grad)
    params = sum(p.numel() for p in model.parameters())
    return {"params": params, "trainable": trainable, "saved_per_pair": per_pair, "saved_fixed": fixed, "peak": peak,
            "fwd_per_pair": t_fwd / n, "train_per_pair": t_train / n,
            "plan_step_bytes": 4 * params + 12 * trainable + fixed + PLAN_PAIRS * per_pair}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--sizes", nargs="+", default=["192x640", "384x1280"])
    ap.add_argument("--batch", type=int, default=1)
    ap.add_argument("--pairs", type=int, default=1, help="pairs a sub-trajectory (T)")
    ap.add_argument("--case", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.case:
        size, frozen, dtype = args.case.split(",")
        print(json.dumps(run_case(size, frozen == "frozen", dtype, args.device, args.batch, args.pairs)))
        return
    from bench_models import peak_gflops

    mm, _ = peak_gflops()
    where = "GPU memory allocated" if args.device.startswith("cuda") else "process RSS"
    print(f"\nmeasured peak: float32 matmul 2048^2 {mm:.1f} GFLOP/s on the CPU ({torch.get_num_threads()} threads); device {args.device}")
    rows = []
    for size in args.sizes:
        for frozen in ("frozen", "fine-tuned"):
            for dtype in ("fp32", "bf16"):
                cmd = [sys.executable, __file__, "--case", f"{size},{frozen},{dtype}", "--device", args.device,
                       "--batch", str(args.batch), "--pairs", str(args.pairs)]
                out = subprocess.run(cmd, capture_output=True, text=True)
                if out.returncode:
                    rows.append([size, frozen, dtype, "failed: " + (out.stderr.strip().splitlines() or ["?"])[-1][:80], *[""] * 6])
                    continue
                r = json.loads(out.stdout.strip().splitlines()[-1])
                rows.append([size, frozen, dtype, f"{r['params'] / 1e6:.1f}", f"{r['trainable'] / 1e6:.1f}",
                             f"{r['saved_per_pair'] / 1e6:.0f} + {r['saved_fixed'] / 1e6:.0f}", f"{r['peak'] / 2**30:.2f}",
                             f"{r['plan_step_bytes'] / 2**30:.1f}", f"{r['fwd_per_pair']:.2f}", f"{r['train_per_pair']:.2f}"])
                print(" | ".join(rows[-1]), flush=True)
    print_table(f"Full-size CL-VO, batch {args.batch} x {args.pairs} pair(s), device {args.device}, matmul peak {mm:.0f} GFLOP/s",
                ["input", "cascade", "precision", "params (M)", "trainable (M)", "saved for backward MB: a pair + once",
                 f"peak {where} GiB", f"plan's step ({PLAN_PAIRS} pairs) GiB, estimated", "forward s/pair", "fwd+bwd s/pair"], rows)
    print("\nplan's step: fp32 weights, gradients and Adam's two moments of the trainable ones, plus what backward keeps for "
          f"{PLAN_PAIRS} pairs; allocator slack and workspaces come on top")


if __name__ == "__main__":
    main()
