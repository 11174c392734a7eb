"""``clvo eval``: a trained model on KITTI-layout sequences -> trajectories, metrics, plots."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier

HELP = "run a trained model on sequences and evaluate it (KITTI trajectories, metrics.json, plots)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("eval", help=HELP, description=HELP, formatter_class=HelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a clvo train checkpoint (checkpoints/best.ckpt)")
    p.add_argument("--data", required=True, help="KITTI-layout root")
    p.add_argument("--sequences", nargs="+", required=True, metavar="NN", help="sequences of --data to run and evaluate")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for NN.txt trajectories, metrics.json, metrics.md, result.zip and plots")
    p.add_argument("--label", help="the model's name in result.zip, as clvo compare shows it (default: the --checkpoint path)")
    p.add_argument("--camera", default="auto", choices=["auto", "image_0", "image_2"], help="auto: image_2 (colour) where present, else image_0")
    p.add_argument("--cache-dir", default="runs/cache", help="decoded frames are cached here (memory-mapped), as in training")
    p.add_argument("--device", default="auto", help="torch device: auto (CUDA where present), cpu, cuda, cuda:N, mps")
    p.add_argument("--runtime", default="torch", choices=["torch", "onnx"], help="onnx: export once, stream on ONNX Runtime (CPU)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_overwrite(p, "trajectories, metrics and plots")
    return p


def run(args) -> int:
    from pathlib import Path

    from ..evaluation.plots import remove_plots, write_plots
    from ..evaluation.report import evaluate_sequences, format_table, write_report
    from ..evaluation.sequences import load_pair
    from ..recordings.readers.kitti import find_sequence
    from ..training.predict import predict_sequences

    out = Path(args.out)
    refuse_earlier([out / "metrics.json", *(out / f"{n}.txt" for n in args.sequences)], args.overwrite)
    files = predict_sequences(Path(args.checkpoint), args.data, args.sequences, out, args.camera, args.cache_dir,
                              progress=not args.no_progress, device=args.device, runtime=args.runtime)
    pairs = [load_pair(n, find_sequence(args.data, n, args.camera).poses_path, f, "kitti", "kitti", "devkit") for n, f in files.items()]
    result, arrays = evaluate_sequences(pairs)
    print(format_table(result))
    write_report(result, out)
    from ..evaluation.result import Result

    info = {"label": args.label or str(args.checkpoint), "checkpoint": str(args.checkpoint), "data": str(args.data), "runtime": args.runtime}
    Result(result, arrays, info).save(out / "result.zip")
    if not args.no_plots:
        write_plots(result, arrays, out)
    else:
        remove_plots(out)
    print(f"wrote trajectories and metrics to {out}")
    return 0
