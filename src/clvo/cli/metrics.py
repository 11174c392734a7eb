"""``clvo metrics``: KITTI devkit (or kitti-odom-eval) errors, ATE and RPE of trajectory files."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, check_out, refuse_earlier

HELP = "evaluate estimated trajectories against ground truth (KITTI devkit t_err/r_err, ATE, RPE)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("metrics", help=HELP, description=HELP, formatter_class=HelpFormatter)
    p.add_argument("--gt", help="ground-truth file, or a folder of NN.txt")
    p.add_argument("--est", required=True, help="estimated file, or a folder of NN.txt")
    p.add_argument("--sequences", "--seqs", dest="seqs", nargs="+", metavar="NN", help="sequences to evaluate (default: every file of --est)")
    p.add_argument("--format", default="kitti", choices=["kitti", "tum", "euroc"], help="file format of both sides")
    p.add_argument("--gt-format", choices=["kitti", "tum", "euroc"], help="ground-truth format, if it differs from --format")
    p.add_argument("--align", default="none", choices=["none", "scale", "scale_7dof", "6dof", "7dof"],
                   help="align the estimate to the ground truth first (kitti-odom-eval's names; default none)")
    p.add_argument("--protocol", default="devkit", choices=["devkit", "kitti-odom-eval"],
                   help="devkit: the official evaluate_odometry.cpp; kitti-odom-eval: that tool's rebasing and gaps")
    p.add_argument("--precision", default="float32", choices=["float32", "float64"],
                   help="devkit arithmetic: float32 as the C++ tool (default), or float64")
    p.add_argument("--max-diff", type=float, default=0.01, help="time-stamp association tolerance in s (TUM/EuRoC)")
    p.add_argument("--out", help="write metrics.json, metrics.md, result.zip (for clvo compare) and PNG plots into this folder")
    p.add_argument("--label", help="the estimate's name in result.zip, as clvo compare shows it (default: the --est path)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_overwrite(p, "metrics and plots")
    p.add_argument("--gps", help="compare with a GPS track instead of ground truth: 't east north up' rows (clvo convert's gps/NN.txt) "
                   "or a Malaga *_GPS.txt; --align 7dof (default) or 6dof")
    p.add_argument("--times", help="with --gps and a KITTI estimate: the sequence's times.txt (frame time stamps)")
    p.add_argument("--gps-max-gap", type=float, default=2.0, help="longest gap between GPS fixes (s) an estimate may be interpolated across")
    return p


def run(args) -> int:
    from pathlib import Path

    check_out(args.out, "metrics.json, metrics.md and plots")
    if args.out:
        refuse_earlier([Path(args.out) / ("gps_metrics.json" if args.gps else "metrics.json")], args.overwrite)
    if args.max_diff < 0:
        raise ValueError(f"--max-diff must be a non-negative time in seconds, got {args.max_diff}")
    if args.gps:
        return run_gps(args)
    if not args.gt:
        raise ValueError("give the ground truth (--gt) or, for data without it, a GPS track (--gps)")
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
        from ..evaluation.plots import remove_plots, write_plots
        from ..evaluation.result import Result

        written = write_report(result, args.out)
        info = {"label": args.label or str(args.est), "gt": str(args.gt), "est": str(args.est), "format": args.format}
        written.append(Result(result, arrays, info).save(Path(args.out) / "result.zip"))
        if not args.no_plots:
            written += write_plots(result, arrays, args.out)
        elif remove_plots(args.out):
            print(f"removed an earlier run's plots from {args.out} (--no-plots)")
        print(f"wrote {len(written)} files to {args.out}")
    return 0


def run_gps(args) -> int:
    import json
    from pathlib import Path

    from ..evaluation.gps import compare_with_gps, plot_over_gps
    from ..io import read_kitti_times, read_trajectory
    from ..io.gps import read_gps_track

    est = read_trajectory(args.est, args.format)
    stamps = est.stamps
    if stamps is None:
        if not args.times:
            raise ValueError(f"{args.est}: KITTI poses carry no time stamps; give the sequence's times.txt with --times")
        stamps = read_kitti_times(args.times)
        if len(stamps) != len(est):
            from ..io import FormatError

            raise FormatError(args.times, None, f"holds {len(stamps)} time stamps for the {len(est)} poses of {args.est}")
    alignment = "7dof" if args.align == "none" else args.align
    cmp = compare_with_gps(est.positions, stamps, read_gps_track(args.gps), alignment, args.gps_max_gap)
    s = cmp.summary()
    name = Path(args.est).stem
    print(f"sequence {name}: compared with GPS ({args.gps}), not ground truth; {s['alignment']} alignment, scale {s['scale']:.4f}")
    print("positions  duration s  rmse m  mean m  median m  max m")
    print(f"{s['positions']:>9d}  {s['duration_s']:>10.1f}  {s['rmse_m']:>6.2f}  {s['mean_m']:>6.2f}  {s['median_m']:>8.2f}  {s['max_m']:>5.2f}")
    if args.out:
        out = Path(args.out)  # checked by run() before any work
        out.mkdir(parents=True, exist_ok=True)
        (out / "gps_metrics.json").write_text(json.dumps({name: s}, indent=2) + "\n")
        written = 1
        if not args.no_plots:
            plot_over_gps(name, cmp, out / f"gps_{name}.png")
            written += 1
        print(f"wrote {written} files to {out}")
    return 0
