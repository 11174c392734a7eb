"""``clvo export``: a trained model as an ONNX step graph for ONNX Runtime (``clvo infer --checkpoint OUT.onnx``)."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier

HELP = "write a trained model as ONNX, for fast inference on a CPU with ONNX Runtime"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("export", help=HELP, formatter_class=HelpFormatter,
                       description=HELP + ": one streaming step (previous frame, frame, LSTM state -> relative pose, LSTM state), "
                                          "the run's config and image normalisation in its metadata; needs pip install -e '.[onnx]'")
    p.add_argument("--checkpoint", required=True, help="a clvo train checkpoint (checkpoints/best.ckpt)")
    p.add_argument("--onnx", required=True, metavar="OUT.onnx", help="the ONNX file to write")
    p.add_argument("--no-check", action="store_true", help="skip running ONNX Runtime beside PyTorch on three frames")
    add_overwrite(p, "the ONNX file")
    return p


def run(args) -> int:
    from pathlib import Path

    import torch

    from ..inference import export_onnx, load_onnx
    from ..training.checkpoint import load_trained

    out = Path(args.onnx)
    if out.suffix != ".onnx":
        raise ValueError(f"--onnx {out}: name the file .onnx (clvo infer picks ONNX Runtime by the suffix)")
    refuse_earlier([out], args.overwrite)
    model, norm, cfg = load_trained(args.checkpoint, "cpu")
    export_onnx(model, out, {"config": cfg, "normalizer": norm.state()})
    print(f"wrote {out} ({out.stat().st_size / 2**20:.1f} MiB)")
    if not args.no_check:
        vo = load_onnx(out)[0]
        frames = torch.rand(3, 1, 3, model.config.height, model.config.width, generator=torch.Generator().manual_seed(0)) - 0.5
        model.reset()
        diff = max((a - b).abs().max().item() for a, b in zip(
            [model.step(f) for f in frames][1:], [vo.step(f) for f in frames][1:]))
        print(f"ONNX Runtime against PyTorch on 3 frames: largest pose difference {diff:.1e}")
        if diff > 1e-4:
            raise ValueError(f"{out}: ONNX Runtime's poses differ from PyTorch's by {diff:.1e} (> 1e-4)")
    return 0
