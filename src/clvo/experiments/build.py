"""The whole report of a plan's output folder: ``results.json``, ``figures/*.png``, ``report.md``
and ``report.html``, from whatever runs have finished (the missing ones marked)."""

import json
from pathlib import Path

import yaml

from . import figures
from .plan import Plan
from .report import HEADLINE, choice_lines, factor_lines, plateau_rows, reading, status, table_i, tested_lines, write_report
from .results import collect
from .runs import plan_runs


def run_configs(plan: Plan, out: Path) -> list[dict]:
    """The ``config.yaml`` every learned run saved (what it really trained with)."""
    cfgs = []
    for r in plan_runs(plan, out):
        f = r.dir / "config.yaml"
        if r.method.kind == "learned" and f.is_file():
            cfgs.append({"method": r.method.name, "seed": r.seed, **yaml.safe_load(f.read_text())})
    return cfgs


def header(plan: Plan, results: dict, cfgs: list[dict], command: str, factor: float, own_wall_s: float) -> list[str]:
    d = results["data"]
    synth = plan.data.synth
    if d["real"]:
        data = f"real recordings in {d['root']}"
    elif synth is not None:
        data = f"rendered by clvo synth (preset {synth.preset}, seed {synth.seed}) in {d['root']}"
    else:
        data = f"rendered data in {d['root']}"
    if d.get("test_root"):
        data += f"; the test sequences are another recording, {d['test_root']}, that no run trained or validated on"
        ts = plan.data.test_synth
        if ts is not None:
            data += (f" (rendered by clvo synth, preset {ts.preset}, seed {ts.seed}" + (f", {ts.size}" if ts.size else "")
                     + (f", written as Malaga extracts with GPS fixes at {ts.gps_hz:g} Hz and {ts.gps_noise_m:g} m of noise, and read back through "
                        "clvo convert --from malaga" if ts.layout == "malaga" else "") + ")")
    tails = f"the last {d['val_from_train']:.0%} of each training sequence" if d["val_from_train"] else ""
    val = " + ".join(p for p in (" ".join(d["val"]), tails) if p)
    sizes = sorted({f"{c['model']['name']} {c['model']['size']} at {c['model']['height']}x{c['model']['width']}" for c in cfgs})
    epochs = sorted({c["curriculum"]["max_epochs"] for c in cfgs})
    per_seq = sorted({c["data"]["per_sequence"] for c in cfgs})
    walls = [s["wall_s"] for e in results["methods"].values() for s in e["seeds"].values() if s.get("wall_s") is not None]
    return [
        f"data: {data}; train {' '.join(d['train'])}, validation {val}, test {' '.join(d['test'])}",
        f"models: {', '.join(sizes) or 'no learned run has started'}",
        f"budget: up to {', '.join(map(str, epochs)) or plan.budget.scaled(factor)} epochs per curriculum stage "
        f"(plan {plan.budget.epochs} x factor {factor:g}), "
        f"{', '.join(map(str, per_seq)) or '-'} sub-trajectories per training sequence per epoch; plan overrides: {' '.join(plan.budget.overrides) or 'none'}",
        f"seeds: {', '.join(map(str, plan.seeds))} (classical baselines are deterministic: one run each)"
        + "".join(f"; {m.name}: seed{'s' * (len(plan.seeds_of(m)) > 1)} {', '.join(map(str, plan.seeds_of(m)))} only"
                  for m in plan.methods if m.kind == "learned" and plan.seeds_of(m) != list(plan.seeds)),
        f"wall time: {sum(walls) / 60:.1f} min over {len(walls)} finished runs; this command {own_wall_s / 60:.1f} min",
        f"commit {results['commit']}; " + ", ".join(f"{k} {v}" for k, v in results["versions"].items()),
        f"command: {command}",
    ]


def sweep_points(plan: Plan, out: Path, results: dict) -> list[tuple]:
    """(alpha, avg test t_err, avg test r_err, their sample sd over seeds or None) of each finished
    ``alpha-sweep`` row, its alpha read from the config its first run trained with."""
    points = []
    for r in plan_runs(plan, out):
        e = results["methods"][r.method.name]
        f = r.dir / "config.yaml"
        if r.method.group == "alpha-sweep" and e["seeds"] and f.is_file() and r.seed == int(next(iter(e["seeds"]))):
            alphas = yaml.safe_load(f.read_text())["curriculum"]["alphas"]
            if len(alphas) == 1:
                mean, sd = e["mean"]["avg"], e["std"]["avg"]
                points.append((float(alphas[0]), mean["t_err_pct"], mean["r_err_deg_per_m"], sd["t_err_pct"], sd["r_err_deg_per_m"]))
    return points


def figure_colours(plan: Plan) -> dict[str, str]:
    """One colour per method for every figure: Table I's rows and the ablation's (the alpha sweep
    is Fig. 2's, drawn on its own axis), so a method keeps its colour from figure to figure and no
    two rows of one figure share one."""
    return figures.colours([m.name for m in plan.methods if m.group != "alpha-sweep"])


FILE_KEYS = ("trajectory", "ground_truth", "gps", "times")


def relative_files(results: dict, folder: Path) -> dict:
    """``results`` with every file a sequence names (trajectory, ground truth, GPS, times) as a path
    relative to ``folder``, where results.json lies: the folder can move, or be copied with its
    files beside it, and a reader still finds what each number was computed from."""
    import os

    out = json.loads(json.dumps(results))
    for entry in out["methods"].values():
        for seed in entry["seeds"].values():
            for s in seed["sequences"].values():
                for k in FILE_KEYS:
                    if s.get(k) and os.path.isabs(s[k]):
                        s[k] = os.path.relpath(s[k], Path(folder).resolve())
    return out


def fig9(arrays: dict, ablation: dict[str, str], learned: dict[str, str], figdir: Path, col: dict[str, str]) -> tuple[Path | None, str]:
    """Fig. 9 with its caption: the curriculum ablation's validation curves, or, in a plan without
    one, every learned row's, which show whether the budget reached a plateau."""
    if ablation:
        return (figures.validation_curves(arrays, ablation, figdir / "fig9_ablation.png", col, "Curriculum ablation on the validation data"),
                "Fig. 9: validation errors against epoch for the curriculum ablation")
    return (figures.validation_curves(arrays, learned, figdir / "fig9_validation.png", col, "Validation errors of the learned rows"),
            "Fig. 9: validation errors against epoch of every learned row (whether each had stopped falling)")


def build(plan: Plan, out: Path, root: str, command: str, factor: float, own_wall_s: float) -> tuple[dict, Path, Path]:
    """Write everything; returns (results, report.md, report.html)."""
    results, arrays = collect(plan, out, root)
    cfgs = run_configs(plan, out)
    results["budget"] = {"epochs_per_stage": plan.budget.scaled(factor), "factor": factor, "overrides": plan.budget.overrides}
    results["command"] = command
    (out / "results.json").write_text(json.dumps(relative_files(results, out), indent=2) + "\n")
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    main = [m.name for m in plan.methods if m.group not in ("ablation", "alpha-sweep")]
    curves = {m.name: m.curve for m in plan.methods if m.curve}
    blocks = [("ul", header(plan, results, cfgs, command, factor, own_wall_s))]
    if plan.description:
        blocks.append(("p", " ".join(plan.description.split())))
    head, rows = table_i(results, main, plan.paper_table, plan.table)
    if plan.table == "kitti":
        blocks += [("h", "Table I: t_err (%) and r_err (deg/m) on the test sequences"),
                   ("p", "KITTI devkit errors over segments of 100-800 m, without any alignment (ORB-SLAM3: kitti-odom-eval after Sim(3), its "
                         "scale being arbitrary); mean ± sample standard deviation over seeds; avg is the mean of the sequences, as in the paper.")]
    elif plan.table == "gps":
        blocks += [("h", "Distances to GPS on the test sequences (no ground truth)"),
                   ("p", "The test data have no ground truth: each estimate is aligned onto the GPS track (Sim(3), Umeyama on the positions "
                         "associated by time, as clvo metrics --gps) and its distance to the GPS positions measured. GPS itself errs by metres, "
                         "so these are distances to GPS, not errors; mean ± sample standard deviation over seeds.")]
    elif plan.table == "real":
        blocks += [("h", "Real test frames: shape, scale and frame-to-frame errors"),
                   ("p", "ATE after Sim(3) (Umeyama on the positions: the shape of the path, whatever its scale), the path-length ratio "
                         "before any alignment (the metric scale), and the RMSE of the frame-to-frame relative pose error; mean ± sample "
                         "standard deviation over seeds; avg is the mean of the sequences.")]
    else:
        blocks += [("h", "Absolute and relative errors on the test sequences"),
                   ("p", "The paths are too short for the devkit's 100-800 m segments, so: ATE, the RMSE of the positions without any alignment "
                         "(every estimate starts at the true first pose), and the RMSE of the frame-to-frame relative pose error; mean ± sample "
                         "standard deviation over seeds; avg is the mean of the sequences.")]
    blocks += [("table", head, rows),
               ("ul", [f"{n}: {status(results['methods'][n])}" for n in main])]
    if any(m.group == "ablation" for m in plan.methods):
        ahead, arows = table_i(results, list(curves), False, plan.table)
        blocks += [("h", "Curriculum ablation (Fig. 9's rows) on the test sequences"), ("table", ahead, arows),
                   ("ul", [f"{n}: {status(results['methods'][n])}" for n in curves])]
    budget_note = (f"Each learned run had up to {plan.budget.scaled(factor)} epochs per curriculum stage; the paper trains up to 200 per stage "
                   "on a GPU, and a budget short of a row's plateau measures early training, not convergence"
                   + (" (Fig. 9's validation curves show where each row stood)." if not curves else "."))
    blocks += [("h", "What this shows"), ("p", reading(results, plan.compare, budget_note, plan.table))]
    if plan.factors:
        lines, close = factor_lines(results, plan.factors, plan.table)
        blocks += [("h", "Which factor carries the gain"),
                   ("p", f"Pairs of rows that differ in one thing, each row's {HEADLINE[plan.table][1]} over its seeds:"), ("ul", lines), ("p", close)]
    plateau = plateau_rows(results)
    if plateau:
        blocks += [("h", "Where the validation error stopped falling"),
                   ("p", "Per seed: the epochs each run trained, its lowest validation t_err (%) 20 epochs before its last and at its end, "
                         "and the share (%) by which those last 20 epochs lowered it (near 0: a plateau):"),
                   ("table", ["method", "epochs", "best validation t_err, 20 epochs before the end -> at the end", "fall (%)"], plateau)]
    if results.get("choices"):
        blocks += [("h", "Choices made on results"),
                   ("p", "Settings of these rows chosen by comparing results (the plan's choices block), and the data each was chosen on:"),
                   ("ul", choice_lines(results))]
    tested = tested_lines(results)
    if tested:
        blocks += [("h", "Checkpoints tested"),
                   ("p", "Each learned run is tested with its best.ckpt: the epoch of lowest validation error over all curriculum stages "
                         "(checkpoint_rule: best, the default), or within the last stage where a run says so (final-stage):"),
                   ("ul", tested)]
    col, shown = figure_colours(plan), {n: arrays[n] for n in main}
    figs = [
        (figures.trajectories(shown, plan.data.test, figdir / "fig5_trajectories.png", col), "Fig. 5: top views of the test sequences against ground truth"),
        (figures.errors_vs_length_and_speed(shown, figdir / "fig6_errors.png", col), "Fig. 6: errors against path length and speed"),
        fig9(arrays, curves, {m.name: m.name for m in plan.methods if m.name in main and m.kind == "learned"}, figdir, col),
        (figures.alpha_sweep(sweep_points(plan, out, results), figdir / "fig2_alpha.png"), "Fig. 2: normalised first-stage errors against alpha"),
    ]
    if plan.table == "gps":
        figs.insert(0, (figures.over_gps(shown, plan.data.test, figdir / "fig7_gps.png", col),
                        "Fig. 7: top views of every method (Sim(3) onto GPS) over the GPS track of each test sequence"))
    if plan.table == "path":
        figs.insert(0, (figures.pose_components(shown, plan.data.test[0], figdir / "fig8_human.png", col),
                        f"Fig. 8: sequence {plan.data.test[0]}: (a) top view, (b) the six pose components against frame, (c) CDF of the absolute error"))
    figs = [(p, c) for p, c in figs if p is not None]
    if figs:
        blocks.append(("h", "Figures"))
        blocks += [("img", p, c) for p, c in figs]
    md, html = write_report(blocks, out, f"clvo reproduce: plan {plan.name}")
    return results, md, html
