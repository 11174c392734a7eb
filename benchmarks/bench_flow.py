"""Flow pretraining and flow evaluation on this CPU: pairs per second for each stage of
``clvo pretrain-flow`` (forward + backward of the trained network, the frozen ones before it
forward only), and for ``clvo flow-eval``'s cascade forward, with OpenCV DIS (medium) and
Farneback timed on the same pairs in the same run. The matmul peak is printed beside the times.

Run: .venv/bin/python benchmarks/bench_flow.py [--quick] [--size tiny|full]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import best_of, print_table  # noqa: E402
from bench_models import peak_gflops  # noqa: E402

from clvo.baselines.optical_flow import dis_flow, farneback_flow  # noqa: E402
from clvo.losses.multiscale import multiscale_epe_loss  # noqa: E402
from clvo.models import FlowNet2CSS  # noqa: E402
from clvo.models.config import SIZES  # noqa: E402
from clvo.models.flownet import nvidia_normalize  # noqa: E402
from clvo.training.flow_pretrain import stage_network, stage_outputs  # noqa: E402


def rendered_pairs(n: int, height: int, width: int) -> np.ndarray:
    """(n, 2, H, W, 3) uint8 consecutive car frames from the synthetic world (real texture, so
    OpenCV's iterations behave as on data)."""
    from clvo.synth import SynthConfig, render_sequence

    _, frames = render_sequence(SynthConfig(sequences=["00"], frames=n + 1, height=height, width=width, seed=5))
    imgs = np.stack([f for f, _ in frames])
    return np.stack([imgs[:-1], imgs[1:]], 1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--size", default="tiny", choices=sorted(SIZES))
    args = ap.parse_args()
    s = SIZES[args.size]
    H, W = s["height"], s["width"]
    batch = 8 if args.size == "tiny" else 1
    repeat = 2 if args.quick else 4
    mm, conv = peak_gflops()
    torch.manual_seed(0)
    net = FlowNet2CSS(width=s["width_mult"], max_displacement=s["max_displacement"], stride2=2)
    pairs = rendered_pairs(batch, H, W)
    x = torch.from_numpy(pairs.astype(np.float32)).permute(0, 4, 1, 2, 3)
    flow = torch.randn(batch, 2, H, W) * 2
    valid = torch.ones(batch, H, W, dtype=torch.bool)
    rows = []
    for stage in ("C", "CS", "CSS"):
        net.requires_grad_(False)
        stage_network(net, stage).requires_grad_(True)

        def step():
            multiscale_epe_loss(stage_outputs(net, nvidia_normalize(x), stage), flow, valid).backward()

        t = best_of(step, repeat=repeat)
        rows.append([f"pretrain stage {stage} (fwd+bwd, batch {batch})", f"{batch / t:.1f}", f"{1000 * t / batch:.1f}"])
    net.eval()
    with torch.no_grad():
        t_eval = best_of(lambda: net.flows(nvidia_normalize(x)), repeat=repeat)
    rows.append([f"flow-eval FlowNet2-CSS, all stages (fwd, batch {batch})", f"{batch / t_eval:.1f}", f"{1000 * t_eval / batch:.1f}"])
    for name, fn in (("OpenCV DIS (medium), same pairs", dis_flow), ("OpenCV Farneback, same pairs", farneback_flow)):
        t = best_of(lambda fn=fn: [fn(p[0], p[1]) for p in pairs], repeat=repeat)
        rows.append([name, f"{batch / t:.1f}", f"{1000 * t / batch:.1f}"])
    base = batch / t_eval
    rows = [r + [f"{float(r[1]) / base:.2f}"] for r in rows]
    print_table(f"bench_flow: {args.size} FlowNet2-CSS at {H}x{W}, {torch.get_num_threads()} threads; "
                f"measured peak {mm:.0f} GFLOP/s matmul, {conv:.0f} GFLOP/s conv",
                ["what", "pairs/s", "ms/pair", "x flow-eval"], rows)


if __name__ == "__main__":
    main()
