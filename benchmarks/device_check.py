"""The device check of a GPU machine, in one short run (about 5 minutes on one GPU): full-size
CL-VO training steps with the KITTI plan's settings (configs/clvo_kitti.yaml: batch 4 of 10
frames, the cascade fine-tuned, ``deterministic: warn``) in float32 and bf16 autocast, with peak
memory, pairs a second and the ops that warned of no deterministic kernel; streaming inference of
200 frames (KITTI's 10 Hz is the goal) through ``clvo infer`` and through the model's ``step``;
and the same inference on this machine's CPU for the ratio. Prints one markdown table.

Run: bash benchmarks/device_check.sh        (or: .venv/bin/python benchmarks/device_check.py --device cuda)
     .venv/bin/python benchmarks/device_check.py --device cpu --quick   (tiny CL-VO: checks the script itself)
"""

import argparse
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def sync(dev):
    if dev.type == "cuda":
        torch.cuda.synchronize()


def matmul_peak(dev, dtype) -> float:
    n = 4096 if dev.type == "cuda" else 2048
    a, b = torch.randn(n, n, device=dev, dtype=dtype), torch.randn(n, n, device=dev, dtype=dtype)
    for _ in range(3):
        a @ b
    sync(dev)
    t0, reps = time.perf_counter(), 20 if dev.type == "cuda" else 3
    for _ in range(reps):
        a @ b
    sync(dev)
    return 2 * n**3 * reps / (time.perf_counter() - t0) / 1e9


def train_steps(cfg, dev, precision: str, steps: int) -> dict:
    """``steps`` optimizer steps of the plan's batch (random frames, random targets), the bounded
    loss of the curriculum's first stage; the first step is a warm-up and is not timed."""
    from clvo.losses import bounded_pose_loss
    from clvo.models import build_model

    torch.manual_seed(0)
    model = build_model(cfg.model).to(dev).train()
    opt = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=cfg.lr)
    B, T1 = cfg.data.batch_size, cfg.data.max_len
    x = torch.randn(B, T1, 3, cfg.model.height, cfg.model.width, device=dev) * 0.3
    y = torch.randn(B, T1 - 1, 6, device=dev) * 0.1
    if dev.type == "cuda":
        torch.cuda.reset_peak_memory_stats()
    caught = []
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        torch.use_deterministic_algorithms(True, warn_only=True)  # deterministic: warn, as the plan's config says
        t0 = None
        for i in range(steps + 1):
            if i == 1:
                sync(dev)
                t0 = time.perf_counter()
            opt.zero_grad(set_to_none=True)
            with torch.autocast(dev.type, dtype=torch.bfloat16, enabled=precision == "bf16-mixed"):
                pred = model(x)
            loss = bounded_pose_loss(pred.float(), y, 1.0, cfg.curriculum.window, cfg.loss.delta, cfg.loss.zeta)
            loss.backward()
            opt.step()
        sync(dev)
        seconds = time.perf_counter() - t0
        torch.use_deterministic_algorithms(False)
        caught = sorted({str(m.message).split(" does not have a deterministic")[0][:60] for m in w if "deterministic" in str(m.message)})
    peak = torch.cuda.max_memory_allocated(dev) / 2**30 if dev.type == "cuda" else float("nan")
    return {"pairs_per_s": steps * B * (T1 - 1) / seconds, "peak_gib": peak, "loss": loss.item(), "nondeterministic": caught}


def make_checkpoint(cfg, path: Path) -> None:
    """An untrained model laid out as ``clvo train`` writes a checkpoint (speed does not need weights)."""
    from omegaconf import OmegaConf

    from clvo.models import build_model

    model = build_model(cfg.model)
    torch.save({"state_dict": {f"model.{k}": v for k, v in model.state_dict().items()},
                "clvo": {"config": OmegaConf.to_container(OmegaConf.structured(cfg)), "normalizer": {"mean": [0.4] * 3, "std": None},
                         "curriculum": {}}}, path)


def stream_rate(checkpoint: Path, dev, frames: int) -> float:
    from clvo.training.checkpoint import load_trained

    model = load_trained(checkpoint, str(dev))[0]
    h, w = model.config.height, model.config.width
    x = torch.rand(frames, 1, 3, h, w, device=dev) - 0.5
    model.reset()
    model.step(x[0])
    model.step(x[1])
    sync(dev)
    t0 = time.perf_counter()
    for f in x[2:]:
        model.step(f)
    sync(dev)
    return (frames - 2) / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--quick", action="store_true", help="tiny CL-VO at 64x192, two steps: a check of this script, on any machine")
    ap.add_argument("--frames", type=int, default=200, help="frames streamed by clvo infer on the device")
    ap.add_argument("--cpu-frames", type=int, default=8, help="frames streamed on the CPU for the ratio")
    args = ap.parse_args()
    from clvo.models.device import resolve_device
    from clvo.training.config import load_config

    dev = resolve_device(args.device)
    size = ["model.size=tiny"] if args.quick else []
    cfg = load_config(str(ROOT / "configs" / "clvo_kitti.yaml"), ["flownet2_css=", "deterministic=warn", *size])
    name = torch.cuda.get_device_name(dev) if dev.type == "cuda" else f"CPU, {torch.get_num_threads()} threads"
    print(f"\ndevice {dev} ({name}); torch {torch.__version__}; float32 matmul {matmul_peak(dev, torch.float32):.0f} GFLOP/s, "
          f"bf16 {matmul_peak(dev, torch.bfloat16):.0f} GFLOP/s; CPU float32 matmul {matmul_peak(torch.device('cpu'), torch.float32):.0f} GFLOP/s")
    rows = []
    steps = 2 if args.quick or dev.type == "cpu" else 10
    for precision in ("32-true", "bf16-mixed"):
        r = train_steps(cfg, dev, precision, steps)
        rows.append([f"train step, {cfg.model.size} CL-VO {cfg.model.height}x{cfg.model.width}, cascade fine-tuned, batch "
                     f"{cfg.data.batch_size}x{cfg.data.max_len} frames", precision, f"{r['pairs_per_s']:.1f}", f"{r['peak_gib']:.2f}",
                     "; ".join(r["nondeterministic"]) or "none"])
        print(" | ".join(rows[-1]), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        make_checkpoint(cfg, tmp / "m.ckpt")
        n = 12 if args.quick else args.frames
        synth = [sys.executable, "-m", "clvo.cli.main", "synth", "--out", str(tmp / "s"), "--sequences", "00", "--frames", str(n),
                 "--size", f"{cfg.model.height}x{cfg.model.width}", "--no-progress", "--workers", "4"]
        subprocess.run(synth, check=True, capture_output=True)
        infer = [sys.executable, "-m", "clvo.cli.main", "infer", "--checkpoint", str(tmp / "m.ckpt"), "--images",
                 str(tmp / "s" / "sequences" / "00" / "image_2"), "--out", str(tmp / "t.txt"), "--device", str(dev), "--no-progress"]
        t0 = time.perf_counter()
        subprocess.run(infer, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        rows.append([f"clvo infer, {n} frames (wall, with start-up and PNG decoding)", "32-true", f"{(n - 1) / wall:.1f}", "", ""])
        on_dev = stream_rate(tmp / "m.ckpt", dev, min(n, 50))
        rows.append(["model.step stream, frames in memory", "32-true", f"{on_dev:.1f}", "", ""])
        if dev.type != "cpu":
            on_cpu = stream_rate(tmp / "m.ckpt", torch.device("cpu"), args.cpu_frames)
            rows.append(["model.step stream on this machine's CPU", "32-true", f"{on_cpu:.2f}", "", f"device / CPU = {on_dev / on_cpu:.0f}x"])
    print_table(f"Device check on {name}", ["what", "precision", "pairs/s", "peak GiB", "ops without a deterministic kernel / note"], rows)
    if not args.quick and dev.type == "cuda":
        print(f"\nKITTI's 10 Hz streamed: {'yes' if on_dev >= 10 else 'no'} ({on_dev:.1f} pairs/s)")


if __name__ == "__main__":
    main()
