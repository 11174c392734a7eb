"""CL-VO and DeepVO on this CPU: pairs per second (forward, forward + backward), FLOPs per pair
(torch.utils.flop_counter), the achieved FLOP rate against this machine's measured peak (a large
float32 matmul and a large convolution, timed in the same run), where the time goes, and the
correlation layer's implementations against the unfold form.

Run: .venv/bin/python benchmarks/bench_models.py [--quick]
"""

import argparse
import sys
import time
from pathlib import Path

import torch
import torch.nn.functional as F
from torch.utils.flop_counter import FlopCounterMode

sys.path.insert(0, str(Path(__file__).parent))
from _timing import best_of, matmul_peak_gflops, print_table  # noqa: E402

from clvo.models import build_model, model_config  # noqa: E402
from clvo.models.flownet import DIV_FLOW, upsample4  # noqa: E402
from clvo.models.ops import correlation_allpairs, correlation_loop, correlation_rows  # noqa: E402


def peak_gflops() -> tuple[float, float]:
    mm = matmul_peak_gflops()
    x, w = torch.randn(8, 256, 48, 160), torch.randn(256, 256, 3, 3)
    t = best_of(lambda: F.conv2d(x, w, padding=1), repeat=3)
    conv = 2 * 8 * 256 * 256 * 9 * 48 * 160 / t / 1e9
    return mm, conv


def flops_per_pair(model, x) -> tuple[float, float]:
    with FlopCounterMode(display=False) as fc:
        model(x)
    fwd = fc.get_total_flops()
    with FlopCounterMode(display=False) as fc:
        model(x).sum().backward()
    return fwd / (x.shape[1] - 1), fc.get_total_flops() / (x.shape[1] - 1)


def where_time_goes(model, x) -> list[tuple[str, float]]:
    """Seconds per part of one forward pass of CL-VO over the pairs of x."""
    pairs = torch.cat([x[:, :-1], x[:, 1:]], 2).flatten(0, 1)
    with torch.no_grad():
        t0 = time.perf_counter()
        flow = upsample4(model.flownetc(pairs)[0] * DIV_FLOW)
        t1 = time.perf_counter()
        inp = model.stage_input(pairs, flow)
        flow = upsample4(model.flownets_1(inp)[0] * DIV_FLOW)
        t2 = time.perf_counter()
        feats = model.flownets_2.encode(model.stage_input(pairs, flow)).flatten(1)
        t3 = time.perf_counter()
        model.regressor(feats.view(x.shape[0], x.shape[1] - 1, -1))
        t4 = time.perf_counter()
    return [("FlowNet-C", t1 - t0), ("FlowNet-S 1 (with warp)", t2 - t1), ("FlowNet-S 2 encoder", t3 - t2), ("2 LSTM + FC", t4 - t3)]


def correlation_unfold(f1, f2, d=20, s=2):
    """The unfold form: every displaced window of f2 materialised at once."""
    B, C, H, W = f1.shape
    k = 2 * (d // s) + 1
    cols = F.unfold(F.pad(f2, (d, d, d, d)), kernel_size=k, dilation=s).view(B, C, k * k, H, W)
    return (cols * f1.unsqueeze(2)).mean(1)


def bench_correlation(rows, B, C, H, W, d, with_unfold):
    f1 = torch.randn(B, C, H, W, requires_grad=True)
    f2 = torch.randn(B, C, H, W, requires_grad=True)
    impls = [("all-pairs bmm + gather", correlation_allpairs), ("rows: banded bmm + gather", correlation_rows),
             ("loop, hand-written backward", correlation_loop)]
    if with_unfold:
        impls.append(("F.unfold", correlation_unfold))
    base = None
    for name, fn in impls:
        def run():
            fn(f1, f2, d, 2).sum().backward()
        t = best_of(run, repeat=2, warmup=1)
        base = base or t
        rows.append([f"{B}x{C}x{H}x{W}, d={d}", name, f"{t * 1e3:.0f}", f"{t / base:.1f}"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="tiny models only")
    args = ap.parse_args()
    torch.manual_seed(0)
    mm, conv = peak_gflops()
    peak = max(mm, conv)
    print(f"\nmeasured peak: float32 matmul 2048^2 {mm:.1f} GFLOP/s, conv 3x3 256->256 at 48x160 {conv:.1f} GFLOP/s ({torch.get_num_threads()} threads)")

    rows, breakdown = [], []
    sizes = ["tiny"] if args.quick else ["tiny", "full"]
    for size in sizes:
        for name in ("clvo", "deepvo"):
            cfg = model_config(name, size)
            model = build_model(cfg)
            T = 4 if size == "tiny" else 1
            x = torch.randn(2 if size == "tiny" else 1, T + 1, 3, cfg.height, cfg.width) * 0.2
            n_pairs = x.shape[0] * T
            f_fwd, f_train = flops_per_pair(model, x)
            model.zero_grad(set_to_none=True)
            model.eval()
            with torch.no_grad():
                t_fwd = best_of(lambda: model(x), repeat=3 if size == "tiny" else 1)
            model.train()

            def train_step():
                model(x).sum().backward()

            t_train = best_of(train_step, repeat=3 if size == "tiny" else 1)
            params = sum(p.numel() for p in model.parameters()) / 1e6
            rows.append([f"{name} {size} {cfg.height}x{cfg.width}", f"{params:.1f}", f"{n_pairs / t_fwd:.2f}", f"{n_pairs / t_train:.2f}",
                         f"{f_fwd / 1e9:.2f}", f"{f_train / 1e9:.2f}",
                         f"{f_fwd * n_pairs / t_fwd / 1e9 / peak:.0%}", f"{f_train * n_pairs / t_train / 1e9 / peak:.0%}"])
            if name == "clvo":
                model.eval()
                parts = where_time_goes(model, x)
                total = sum(t for _, t in parts)
                breakdown += [[f"clvo {size}", p, f"{t / n_pairs * 1e3:.1f}", f"{t / total:.0%}"] for p, t in parts]
            model = None  # free the large model before the next size
    print_table("Pairs per second on this CPU, FLOPs per pair, fraction of measured peak",
                ["model", "params (M)", "fwd pairs/s", "fwd+bwd pairs/s", "GFLOP/pair fwd", "GFLOP/pair fwd+bwd", "peak fwd", "peak fwd+bwd"], rows)
    print_table("Where CL-VO's forward time goes", ["model", "part", "ms/pair", "share"], breakdown)

    corr = []
    bench_correlation(corr, 4, 64, 8, 24, 8, with_unfold=True)  # tiny: 64x192 input, width 1/4, d = 8
    if not args.quick:
        bench_correlation(corr, 4, 256, 24, 80, 20, with_unfold=False)  # full: 192x640 input
        bench_correlation(corr, 1, 256, 24, 80, 20, with_unfold=True)
        bench_correlation(corr, 1, 256, 48, 160, 20, with_unfold=False)  # full: 384x1280, KITTI's size rounded up
    print_table("Correlation forward + backward (ms); the layer picks all-pairs up to 4096 positions, rows above",
                ["features", "implementation", "ms", "x first"], corr)


if __name__ == "__main__":
    main()
