"""``clvo reproduce``: a plan's runs (skipping finished ones, resuming interrupted ones), then
``results.json`` and the report; or the commands to spread the runs elsewhere."""

import argparse

from .helpformat import HelpFormatter

HELP = "run a reproduction plan (methods x seeds on one split) and write results.json and the report"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("reproduce", help=HELP, description=HELP + ". Repeating the command skips finished runs and resumes "
                       "interrupted ones.", formatter_class=HelpFormatter)
    p.add_argument("--plan", required=True, help="a plan file (configs/reproduce/synthetic.yaml, kitti.yaml, demo.yaml)")
    p.add_argument("--data", help="KITTI-layout root (default: the plan's; rendered first when the plan says how and it is missing)")
    p.add_argument("--test-data", help="KITTI-layout root of the test sequences when they are another recording (the malaga plan: "
                   "clvo convert --from malaga ...); default: the plan's data.test_root, else --data")
    p.add_argument("--out", help="output folder (default runs/reproduce/PLAN)")
    p.add_argument("--seeds", type=int, help="use this many seeds (the plan's first K, then the next integers)")
    p.add_argument("--budget", type=float, default=1.0, help="scale the plan's epochs per stage by this factor")
    p.add_argument("--only", nargs="+", metavar="METHOD[/seedK]", help="run only these (method names or folder names); no report")
    p.add_argument("--print-commands", action="store_true", help="print one self-contained command per run and exit")
    p.add_argument("--collect", action="store_true", help="only build the report from the runs that have finished")
    p.add_argument("--publish", metavar="DIR", help="after the report, copy it with its figures, results.json and every test trajectory into "
                   "DIR (e.g. docs/results/NAME), and the ground truth where clvo synth rendered it, so results.json's files are "
                   "paths relative to it")
    p.add_argument("--prepare", action="store_true", help="only render the plan's data (before running --print-commands' lines in parallel)")
    p.add_argument("--runtime", default="torch", choices=["torch", "onnx"],
                   help="what learned and checkpoint rows predict their test sequences on: torch (CUDA where present), or onnx: "
                        "exported once, streamed by ONNX Runtime on the CPU (pip install -e '.[onnx]'); adapted rows stay on torch")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def render_if_missing(plan, root: str, progress: bool = True) -> None:
    """Render the plan's data where its root lacks sequences; with ``synth.every`` > 1 the frames are
    rendered into ``ROOT/rendered`` and every k-th is converted into ROOT (as ``clvo convert --every``).
    A test recording (``data.test_root``) is rendered by ``data.test_synth`` where it says how."""
    from pathlib import Path

    d = plan.data
    if d.test_root:
        absent = [n for n in d.test if not (Path(d.test_root) / "sequences" / n).is_dir()]
        if absent and d.test_synth is None:
            raise FileNotFoundError(f"{d.test_root}: test sequences {' '.join(absent)} are missing; convert the recordings first "
                                    f"(clvo convert --from malaga SRC --out {d.test_root} --sequence NN) or give --test-data")
        if absent:
            _render_test_recording(d.test_synth, d.test_root, d.test, progress)
    wanted = sorted(set(d.train + d.val + ([] if d.test_root else d.test)))
    have = [n for n in wanted if (Path(root) / "poses" / f"{n}.txt").is_file()]
    if len(have) == len(wanted):
        return
    spec = plan.data.synth
    if spec is None:
        missing = " ".join(sorted(set(wanted) - set(have)))
        raise FileNotFoundError(f"{root}: sequences {missing} are missing and plan {plan.name} does not say how to render them; "
                                "give --data ROOT (KITTI layout)")
    _render(spec, root, set(wanted) - set(have), progress)


def _render(spec, root, absent: set[str], progress: bool = True):
    """Render ``spec`` into ``root`` (with ``every`` > 1, into ``root/rendered`` and every k-th frame
    into ``root``); ``absent`` names the sequences wanted there, for the errors."""
    import os
    from pathlib import Path

    from ..recordings.convert import parse_size
    from ..synth.generate import generate_dataset, preset_config

    missing = " ".join(sorted(absent))
    target = Path(root) / "rendered" if spec.every > 1 else Path(root)
    if (target / "manifest.json").exists():
        raise FileExistsError(f"{target} holds rendered data without sequences {missing}; choose another --data or remove it")
    held = sorted(p.name for p in target.iterdir()) if target.is_dir() else []
    if held:
        raise FileNotFoundError(f"{target}: sequences {missing} (with poses/NN.txt) are missing; the folder holds {' '.join(held[:12])}"
                                f"{' ...' if len(held) > 12 else ''} and is not a complete clvo render, so nothing is rendered into it: "
                                "give a --data root that holds every sequence the plan names, or an empty or new folder to render into "
                                "(an interrupted render: delete it and run again)")
    if spec.every > 1:
        blocked = [n for n in sorted(absent) if (Path(root) / "sequences" / n).is_dir() and any((Path(root) / "sequences" / n).iterdir())]
        if blocked:
            raise FileExistsError(f"{Path(root) / 'sequences'}: {' '.join(blocked)} hold frames but no poses/NN.txt, so every "
                                  f"{spec.every}th rendered frame could not be written there: delete those sequence folders (an "
                                  "interrupted run) or give another --data")
    changes = {"seed": spec.seed, "stereo": spec.stereo}
    if spec.size:
        changes["height"], changes["width"] = parse_size(spec.size, option="the plan's size")
    cfg = preset_config(spec.preset, spec.sequences or None, spec.frames or None, **changes)
    print(f"clvo reproduce: rendering the plan's data into {target} (clvo synth --preset {spec.preset} --seed {spec.seed})", flush=True)
    generate_dataset(target, cfg, workers=min(2, os.cpu_count() or 1), progress=progress)
    if spec.every > 1:
        from ..recordings.convert import write_kitti_sequence
        from ..recordings.readers import read_kitti

        print(f"clvo reproduce: keeping every {spec.every}th frame in {root} (clvo convert --from kitti --every {spec.every})", flush=True)
        for name in cfg.sequences:
            write_kitti_sequence(read_kitti(target, name).every(spec.every), root, name, progress=False)


def _render_test_recording(spec, test_root: str, test: list[str], progress: bool = True) -> None:
    """The test recording rendered into ``test_root``: in the KITTI layout, or (``layout: malaga``)
    into ``test_root/rendered``, each sequence written as a Málaga extract under ``test_root/extracts``
    and converted back as ``clvo convert --from malaga`` converts a real one, so that only the GPS
    track and the frames reach the test."""
    import shutil
    from dataclasses import replace
    from pathlib import Path

    if spec.layout == "kitti":
        return _render(spec, test_root, set(test), progress)
    from ..recordings.convert import write_kitti_sequence
    from ..recordings.readers import read_malaga
    from ..synth.malaga import write_malaga_extract

    rendered = Path(test_root) / "rendered"
    if not all((rendered / "poses" / f"{n}.txt").is_file() for n in spec.sequences):
        _render(replace(spec, every=1), rendered, set(spec.sequences), progress)
    for i, name in enumerate(spec.sequences):
        if (Path(test_root) / "sequences" / name).is_dir():
            continue
        extract = Path(test_root) / "extracts" / f"malaga-urban-dataset-extract-{name}"
        if extract.exists():
            shutil.rmtree(extract)  # an interrupted earlier write
        print(f"clvo reproduce: writing {name} as a Malaga extract ({extract}) and converting it (clvo convert --from malaga)", flush=True)
        write_malaga_extract(rendered, name, extract, gps_noise_m=spec.gps_noise_m, gps_hz=spec.gps_hz, seed=spec.seed * 1000 + i)
        write_kitti_sequence(read_malaga(extract), test_root, name, progress=False)


def run(args) -> int:
    import shlex
    import sys
    import time
    from pathlib import Path

    from ..experiments.build import build
    from ..experiments.execute import RunningElsewhere, execute
    from ..experiments.plan import load_plan
    from ..experiments.runs import plan_runs
    from ..training.logs import quiet_lightning

    t0 = time.time()
    plan_file = Path(args.plan)
    plan = load_plan(plan_file)
    if args.seeds is not None:
        if args.seeds < 1:
            raise ValueError(f"--seeds must be at least 1, got {args.seeds}")
        extra = [max(plan.seeds) + 1 + i for i in range(max(0, args.seeds - len(plan.seeds)))]
        plan.seeds = (plan.seeds + extra)[: args.seeds]
    if args.runtime == "onnx":
        import importlib.util

        if importlib.util.find_spec("onnxruntime") is None:
            raise ModuleNotFoundError("--runtime onnx needs ONNX Runtime: pip install -e '.[onnx]'")
    if args.publish and (args.only or args.prepare or args.print_commands):
        raise ValueError("--publish copies the whole report: give it with --collect or a full run, not with --only, --prepare or --print-commands")
    if args.budget <= 0:
        raise ValueError(f"--budget must be a positive factor, got {args.budget}")
    root = args.data or plan.data.root
    if args.test_data:
        if plan.data.test_root and Path(args.test_data).resolve() != Path(plan.data.test_root).resolve():
            plan.data.test_synth = None  # another recording than the one the plan renders: it must be there
        plan.data.test_root = args.test_data
    out = Path(args.out or f"runs/reproduce/{plan.name}")
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"--out {out} is a file; give a folder")
    if args.collect and not out.is_dir():
        raise FileNotFoundError(f"--out {out}: no such folder, so no runs to collect; run the plan first (without --collect), or give the --out it ran into")
    runs = plan_runs(plan, out, args.only)
    if args.collect and not any(r.finished() or r.not_run_file.is_file() for r in runs):
        raise FileNotFoundError(f"--out {out}: no run of plan {plan.name} has finished there, so a report would be all gaps; run the plan "
                                "first (without --collect), or give the --out it ran into")
    common = ["--plan", str(plan_file), "--data", root, *(["--test-data", plan.data.test_root] if plan.data.test_root else []),
              "--out", str(out), "--budget", f"{args.budget:g}", "--seeds", str(len(plan.seeds)),
              *(["--runtime", args.runtime] if args.runtime != "torch" else [])]
    if args.print_commands:  # stdout: one line per run, for GNU parallel or a job array; the steps around them on stderr
        prog = sys.argv[0] if Path(sys.argv[0]).name == "clvo" else "clvo"
        print(f"first, once: {shlex.join([prog, 'reproduce', *common, '--prepare'])}", file=sys.stderr)
        for r in runs:
            print(shlex.join([prog, "reproduce", *common, "--only", r.key]))
        print(f"then, when every run is done: {shlex.join([prog, 'reproduce', *common, '--collect'])}", file=sys.stderr)
        return 0
    command = shlex.join(["clvo", "reproduce", *(sys.argv[2:] if len(sys.argv) > 2 and sys.argv[1] == "reproduce" else common)])
    changed = changed_runs(plan, plan_file, runs, root, args.budget)
    if changed and not args.collect:
        raise ValueError(f"{len(changed)} run(s) under {out} started with other settings than the plan now gives, so reusing or resuming "
                         "them would report a budget or split the report does not state:\n" + "\n".join(changed) + "\ndelete those run folders to "
                         "run them again, or give another --out (or the --budget and --data they were run with)")
    if changed:
        print("clvo reproduce: warning: these finished runs were made with other settings than the plan now gives:\n" + "\n".join(changed), flush=True)
    if not args.collect:
        render_if_missing(plan, root, progress=not args.no_progress)
        if args.prepare:
            return 0
        quiet_lightning()
        for i, r in enumerate(runs, 1):
            state = "finished already" if r.finished() else "running"
            print(f"clvo reproduce [{i}/{len(runs)}] {r.label}: {state}", flush=True)
            t = time.time()
            try:
                result = execute(plan, plan_file, r, root, args.budget, progress=not args.no_progress, runtime=args.runtime)
            except RunningElsewhere as exc:
                if args.only:
                    raise
                print(f"clvo reproduce [{i}/{len(runs)}] {r.label}: left alone, {exc}", flush=True)
                continue
            if result != "skipped":
                print(f"clvo reproduce [{i}/{len(runs)}] {r.label}: {result} in {(time.time() - t) / 60:.1f} min", flush=True)
        if args.only:
            return 0
    results, md, html = build(plan, out, root, command, args.budget, time.time() - t0)
    print(summary(results, plan))
    print(f"wrote {out / 'results.json'}, {md} and {html}")
    if args.publish:
        from ..experiments.publish import publish

        print(f"published to {publish(out, args.publish)}")
    return 0


def changed_runs(plan, plan_file, runs, root: str, budget: float) -> list[str]:
    """One line per run whose saved config differs from the plan's now, naming what changed."""
    from ..experiments.runs import config_changes

    lines = []
    for r in runs:
        ch = config_changes(plan, plan_file, r, root, budget)
        if ch:
            lines.append(f"  {r.dir}: " + ", ".join(f"{k} {a!r} -> {b!r}" for k, (a, b) in ch.items()))
    return lines


def summary(results: dict, plan) -> str:
    """A method per line: the headline error per test sequence (t_err, or ATE for short paths), the
    averages of the table's columns, mean ± sd over seeds (the report holds the paper's layout)."""
    from ..experiments.report import COLUMNS, cell, status

    test = results["data"]["test"]
    cols = COLUMNS[plan.table]
    (key, label, digits), units = cols[0], {"t_err (%)": "t_err %", "r_err (deg/m)": "r_err deg/m"}
    short = lambda lab: units.get(lab, lab)
    head = ["method", *[f"{n} {short(label)}" for n in test], *[f"avg {short(lab)}" for _, lab, _ in cols], "runs"]
    rows = []
    for m in plan.methods:
        e = results["methods"][m.name]
        if not e["seeds"]:
            rows.append([m.name, *["-"] * (len(test) + len(cols)), status(e)])
            continue
        mean, sd = e["mean"], e["std"]
        per_seq = [cell(mean["sequences"][n][key], sd["sequences"][n][key], digits) for n in test]
        avg = [cell(mean["avg"][k], sd["avg"][k], d) for k, _, d in cols]
        rows.append([m.name, *per_seq, *avg, status(e)])
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    fmt = lambda r: "  ".join(c.ljust(w) if i in (0, len(r) - 1) else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
    return "\n".join([fmt(head).rstrip(), "-" * len(fmt(head).rstrip()), *(fmt(r).rstrip() for r in rows)])
