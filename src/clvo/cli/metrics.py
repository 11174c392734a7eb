"""``clvo metrics``: KITTI devkit (or kitti-odom-eval) errors, ATE and RPE of trajectory files."""

import argparse

HELP = "evaluate estimated trajectories against ground truth (KITTI devkit t_err/r_err, ATE, RPE)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("metrics", help=HELP, description=HELP)
    p.add_argument("--gt", required=True, help="ground-truth file, or a folder of NN.txt")
    p.add_argument("--est", required=True, help="estimated file, or a folder of NN.txt")
    p.add_argument("--seqs", nargs="+", metavar="NN", help="sequences to evaluate (default: every file of --est)")
    p.add_argument("--format", default="kitti", choices=["kitti", "tum", "euroc"], help="file format of both sides (default kitti)")
    p.add_argument("--gt-format", choices=["kitti", "tum", "euroc"], help="ground-truth format, if it differs from --format")
    p.add_argument("--align", default="none", choices=["none", "scale", "scale_7dof", "6dof", "7dof"],
                   help="align the estimate to the ground truth first (kitti-odom-eval's names; default none)")
    p.add_argument("--protocol", default="devkit", choices=["devkit", "kitti-odom-eval"],
                   help="devkit: the official evaluate_odometry.cpp; kitti-odom-eval: that tool's rebasing and gaps")
    p.add_argument("--precision", default="float32", choices=["float32", "float64"],
                   help="devkit arithmetic: float32 as the C++ tool (default), or float64")
    p.add_argument("--max-diff", type=float, default=0.01, help="time-stamp association tolerance in s (TUM/EuRoC)")
    p.add_argument("--out", help="write metrics.json, metrics.md and PNG plots into this folder")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    return p


def run(args) -> int:
    from ..evaluation.report import evaluate_sequences, format_table, write_report
    from ..evaluation.sequences import find_pairs, load_pair

    gt_format = args.gt_format or args.format
    pairs = [
        load_pair(name, g, e, gt_format, args.format, args.protocol, args.max_diff)
        for name, g, e in find_pairs(args.gt, args.est, args.seqs, gt_format, args.format)
    ]
    result, arrays = evaluate_sequences(pairs, args.protocol, args.align, args.precision)
    print(f"protocol {result['protocol']}, alignment {result['alignment']}, precision {result['precision']}")
    print(format_table(result))
    if args.out:
        written = write_report(result, args.out)
        if not args.no_plots:
            from ..evaluation.plots import write_plots

            written += write_plots(result, arrays, args.out)
        print(f"wrote {len(written)} files to {args.out}")
    return 0
