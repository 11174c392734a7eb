"""``clvo compare``: several evaluations side by side from their ``result.zip`` files (what
``clvo metrics --out`` writes), as evo's ``evo_res``: one table per sequence and the mean, and
with ``--out`` the tables as Markdown and JSON, top views of every estimate over the ground truth
and the ATE's CDF."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, check_out, refuse_earlier

HELP = "compare evaluations side by side from the result.zip files clvo metrics --out writes"
COLUMNS = (("t_err_pct", "t_err (%)", 3), ("r_err_deg_per_100m", "r_err (deg/100m)", 3), ("ate_rmse_m", "ATE (m)", 3),
           ("ate_rmse_sim3_m", "ATE Sim(3) (m)", 3), ("path_length_ratio", "path ratio", 3), ("rpe_trans_rmse_m", "RPE (m)", 4),
           ("rpe_rot_rmse_deg", "RPE (deg)", 4))
MEAN = "mean of sequences"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("compare", help=HELP, description=HELP, formatter_class=HelpFormatter)
    p.add_argument("results", nargs="+", metavar="RESULT", help="result.zip files, or folders holding one (clvo metrics --out)")
    p.add_argument("--labels", nargs="+", help="a name for each result (default: each one's --label, else its --est path)")
    p.add_argument("--out", help="write compare.md, compare.json and PNG plots into this folder")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_overwrite(p, "a comparison")
    return p


def load_results(paths: list[str], labels: list[str] | None):
    """The results, each under a distinct label."""
    from pathlib import Path

    from ..evaluation.result import Result

    if labels and len(labels) != len(paths):
        raise ValueError(f"--labels gives {len(labels)} names for {len(paths)} results")
    results = [Result.load(Path(p) / "result.zip" if Path(p).is_dir() else p) for p in paths]
    names = list(labels) if labels else [r.label for r in results]
    for i, n in enumerate(names):
        if names.count(n) > 1:
            names[i] = f"{n} [{i + 1}]"
    return dict(zip(names, results))


def comparison(results: dict) -> dict:
    """``{sequence or MEAN: {label: {metric: value}}}`` over every sequence any result holds; a
    result without a sequence has no entry there, and the mean is each result's own."""
    seqs = list(dict.fromkeys(n for r in results.values() for n in r.metrics["sequences"]))
    table = {n: {label: {k: r.metrics["sequences"][n].get(k) for k, _, _ in COLUMNS} for label, r in results.items()
                 if n in r.metrics["sequences"]} for n in seqs}
    table[MEAN] = {}
    for label, r in results.items():
        per = [r.metrics["sequences"][n] for n in r.metrics["sequences"]]
        row = {}
        for k, _, _ in COLUMNS:
            vals = [s.get(k) for s in per if s.get(k) is not None]
            row[k] = sum(vals) / len(vals) if vals else None
        table[MEAN][label] = row
    return table


def _cell(v, digits: int) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def rows(block: dict, labels: list[str]) -> list[list[str]]:
    return [[label] + [_cell(block[label][k], d) if label in block else "-" for k, _, d in COLUMNS] for label in labels]


def text(table: dict, labels: list[str]) -> str:
    head = ["estimate"] + [h for _, h, _ in COLUMNS]
    out = []
    for name, block in table.items():
        body = rows(block, labels)
        widths = [max(len(r[i]) for r in [head] + body) for i in range(len(head))]
        fmt = lambda r: "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths)))
        out += [name if name == MEAN else f"sequence {name}", fmt(head), "-" * len(fmt(head)), *map(fmt, body), ""]
    return "\n".join(out).rstrip()


def markdown(table: dict, labels: list[str]) -> str:
    from ..evaluation.report import markdown_table

    md = ["# Comparison", ""]
    for name, block in table.items():
        md += [f"## {name if name == MEAN else 'Sequence ' + name}", ""]
        md += markdown_table(["estimate"] + [h for _, h, _ in COLUMNS], rows(block, labels)) + [""]
    md.append("ATE after each result's own alignment (clvo metrics --align); ATE Sim(3) of the estimate as given; path ratio "
              "estimated over true path length; t_err and r_err over KITTI's 100-800 m segments.")
    return "\n".join(md) + "\n"


def plots(results: dict, out) -> list:
    from ..evaluation.plots import draw_ate_cdf, draw_top_view, pyplot, save

    colours = [f"C{i}" for i in range(10)]
    paths = []
    seqs = list(dict.fromkeys(n for r in results.values() for n in r.arrays))
    for n in seqs:
        have = [(label, r.arrays[n]) for label, r in results.items() if n in r.arrays]
        fig, (top, side) = pyplot().subplots(1, 2, figsize=(12, 6))
        draw_top_view(top, have[0][1]["gt"][:, [0, 2], 3], [(label, a["est"][:, [0, 2], 3], colours[i % 10]) for i, (label, a) in enumerate(have)])
        top.set_title(f"Sequence {n}: top view")
        top.legend(loc="best", fontsize=8)
        draw_ate_cdf(side, {label: a["ate_errors"] for label, a in have}, {label: colours[i % 10] for i, (label, _) in enumerate(have)})
        side.set_title(f"Sequence {n}: CDF of absolute trajectory error")
        paths.append(save(fig, out / f"compare_{n}.png"))
    return paths


def run(args) -> int:
    import json
    from pathlib import Path

    out = Path(args.out) if args.out else None
    check_out(out, "compare.md, compare.json and plots")
    if out is not None:
        refuse_earlier([out / "compare.json"], args.overwrite)
    results = load_results(args.results, args.labels)
    for n in dict.fromkeys(n for r in results.values() for n in r.arrays):
        gts = [r.arrays[n]["gt"] for r in results.values() if n in r.arrays]
        if any(g.shape != gts[0].shape or not _same(g, gts[0]) for g in gts[1:]):
            print(f"warning: the results do not share sequence {n}'s ground truth (another file, frames or protocol); "
                  "its rows are not like for like")
    table = comparison(results)
    labels = list(results)
    print(text(table, labels))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for old in out.glob("compare_*.png"):
            old.unlink()
        (out / "compare.md").write_text(markdown(table, labels))
        (out / "compare.json").write_text(json.dumps({"results": {label: str(p) for label, p in zip(labels, args.results)}, "table": table}, indent=1) + "\n")
        written = 2 + (0 if args.no_plots else len(plots(results, out)))
        print(f"wrote {written} files to {out}")
    return 0


def _same(a, b) -> bool:
    """Ground truths alike up to the alignment of each result (which moves the estimate, not the truth)."""
    import numpy as np

    return bool(np.allclose(a, b, atol=1e-6))
