"""``report.md`` and a self-contained ``report.html`` (figures embedded) from ``results.json``'s
dict and the figures: a header saying what was run, the analogue of the paper's Table I, the
ablation, the figures and a plain-words reading of what the numbers do and do not show."""

import base64
import html
from itertools import accumulate
from pathlib import Path

from ..evaluation.report import markdown_table
from .plan import CHECKPOINT_KINDS

# The paper's Table I (KITTI, trained on 00 01 02 08 09): t_err %, r_err deg/m. Shown only beside
# the kitti plan, in columns labelled as the paper's.
PAPER_TABLE_I = {
    "VISO2-M": {"03": (28.14, 0.0230), "04": (33.92, 0.0177), "05": (14.65, 0.0397), "06": (19.54, 0.0249), "07": (12.69, 0.0647), "10": (30.39, 0.0306),
                "avg": (23.22, 0.0334)},
    "DeepVO": {"03": (10.71, 0.0479), "04": (9.95, 0.0407), "05": (8.02, 0.0265), "06": (7.10, 0.0186), "07": (16.20, 0.0380), "10": (9.04, 0.0391),
               "avg": (10.17, 0.0351)},
    "DeepVO+GA-CL": {"03": (8.36, 0.0353), "04": (8.66, 0.0308), "05": (5.81, 0.0210), "06": (7.39, 0.0183), "07": (9.79, 0.0413), "10": (8.30, 0.0303),
                     "avg": (8.05, 0.0294)},
    "CL-VO": {"03": (8.12, 0.0347), "04": (7.57, 0.0261), "05": (5.77, 0.0200), "06": (7.66, 0.0166), "07": (6.79, 0.0300), "10": (8.29, 0.0294),
              "avg": (7.37, 0.0267)},
    "VISO2-S": {"03": (3.21, 0.0325), "04": (2.12, 0.0212), "05": (1.53, 0.0160), "06": (1.48, 0.0158), "07": (1.85, 0.0191), "10": (1.17, 0.0130),
                "avg": (1.89, 0.0196)},
}


# The columns of each table kind: (results key, label, digits).
COLUMNS = {
    "kitti": [("t_err_pct", "t_err (%)", 2), ("r_err_deg_per_m", "r_err (deg/m)", 4)],
    "path": [("ate_rmse_m", "ATE (m)", 3), ("rpe_trans_rmse_m", "RPE (m/frame)", 4), ("rpe_rot_rmse_deg", "RPE (deg/frame)", 3)],
    "real": [("ate_rmse_sim3_m", "ATE Sim(3) (m)", 3), ("path_length_ratio", "path ratio", 3), ("rpe_trans_rmse_m", "RPE (m/frame)", 4),
             ("rpe_rot_rmse_deg", "RPE (deg/frame)", 3)],
    "gps": [("gps_rmse_m", "RMSE to GPS (m)", 2), ("gps_median_m", "median to GPS (m)", 2), ("gps_scale", "Sim(3) scale", 3)],
}
HEADLINE = {"kitti": ("t_err_pct", "average t_err", " %", "the paper reports CL-VO 27.5 % lower than DeepVO on KITTI"),
            "path": ("ate_rmse_m", "average ATE", " m", "the paper's Fig. 8 shows CL-VO within 2 m of the truth all the time and DeepVO drifting further"),
            "real": ("ate_rmse_sim3_m", "average ATE after Sim(3)", " m", "the paper trains on real KITTI; this table tests models trained on renders"),
            "gps": ("gps_rmse_m", "average RMSE to GPS", " m",
                    "the paper's Fig. 7 shows CL-VO near GPS and VISO2-S, and DeepVO and VISO2-M drifting further, without numbers")}


def cell(mean: float | None, std: float | None, digits: int) -> str:
    if mean is None:
        return "-"
    return f"{mean:.{digits}f}" + (f" ± {std:.{digits}f}" if std is not None else "")


def status(entry: dict) -> str:
    if entry["not_run"]:
        return f"not run: {entry['not_run']}"
    done = len(entry["seeds"])
    missing = entry["missing"]
    return f"{done} seed{'s' if done != 1 else ''}" + (f"; missing seeds {', '.join(map(str, missing))}" if missing else "")


def table_i(results: dict, names: list[str], paper: bool, table: str = "kitti") -> tuple[list[str], list[list[str]]]:
    """Rows: test sequences and their average; the ``table`` kind's columns per method (Table I:
    t_err %, r_err deg/m), mean ± sample sd over seeds."""
    test = results["data"]["test"]
    cols = COLUMNS[table]
    head = ["seq"]
    for n in names:
        head += [f"{n} {label}" for _, label, _ in cols]
    paper_cols = [p for p in PAPER_TABLE_I] if paper else []
    for p in paper_cols:
        head += [f"paper {p} t_err (%)", f"paper {p} r_err (deg/m)"]
    rows = []
    for seq in [*test, "avg"]:
        row = [seq]
        for n in names:
            e = results["methods"][n]
            if e["not_run"] or not e["seeds"]:
                row += ["not run" if e["not_run"] else "missing"] + [""] * (len(cols) - 1)
                continue
            mean, std = (e["mean"]["avg"], e["std"]["avg"]) if seq == "avg" else (e["mean"]["sequences"][seq], e["std"]["sequences"][seq])
            row += [cell(mean.get(k), std.get(k), digits) for k, _, digits in cols]
        for p in paper_cols:
            v = PAPER_TABLE_I[p].get(seq)
            row += [f"{v[0]:.2f}", f"{v[1]:.4f}"] if v else ["", ""]
        rows.append(row)
    return head, rows


def reading(results: dict, compare: list[str], budget_note: str, table: str = "kitti") -> str:
    """A plain-words paragraph: the headline comparison with its seed spread, and the limits."""
    m = results["methods"]
    key, what, unit, paper = HEADLINE[table]
    parts = []
    if len(compare) == 2 and all(c in m and m[c]["seeds"] for c in compare):
        a, b = compare
        ta, tb = m[a]["mean"]["avg"].get(key), m[b]["mean"]["avg"].get(key)
        sa, sb = m[a]["std"]["avg"].get(key), m[b]["std"]["avg"].get(key)
        if ta is not None and tb is not None:
            rel = (tb - ta) / tb * 100.0
            word = "lower" if rel > 0 else "higher"
            spread = ""
            if sa is not None and sb is not None:
                separated = abs(ta - tb) > sa + sb
                spread = (f" The seeds' spreads ({sa:.2f} and {sb:.2f}{unit}) {'do not overlap' if separated else 'overlap'}: "
                          f"{'the difference is larger than the seed-to-seed variation' if separated else 'this many seeds cannot tell the two apart'}.")
            else:
                spread = " With one seed the spread is unknown, so this says nothing about which method is better."
            parts.append(f"{a} has an {what} of {ta:.2f}{unit} against {tb:.2f}{unit} for {b}, {abs(rel):.0f} % {word} "
                         f"({paper}).{spread}")
    refs = [(n, e) for n, e in m.items() if e.get("group") == "reference" and e["seeds"] and e["mean"]["avg"].get(key) is not None]
    learned = [(n, e) for n, e in m.items() if e.get("kind") in ("learned", *CHECKPOINT_KINDS) and e["seeds"] and e["mean"]["avg"].get(key) is not None]
    for ref, r in refs:
        below = [n for n, e in learned if e["mean"]["avg"][key] < r["mean"]["avg"][key]]
        parts.append(f"Predicting the {ref} for every frame gives {r['mean']['avg'][key]:.2f}{unit}; "
                     + (f"of the learned rows, {', '.join(below)} {'is' if len(below) == 1 else 'are'} below it on average."
                        if below else "no learned row is below it on average: at this budget they have not learnt more than that."))
    if table == "real":
        parts.append("Every learned row was trained on rendered frames only; the test frames are real. The path ratio is the estimate's "
                     "path length over the truth's before any alignment: 1 where the metric scale learned from renders holds.")
    elif not results["data"]["real"]:
        scene, theirs = ("walks", "the paper's human-motion data") if table == "path" else ("streets", "KITTI")
        parts.append(f"The data are rendered, not {theirs}: these numbers test the protocol and the relative ordering of the methods on "
                     f"synthetic {scene}, and are not comparable with the paper's values.")
    parts.append(budget_note)
    parts.append(held_out_sentence(results))
    return " ".join(p for p in parts if p)


def _paired(with_: dict, without: dict, key: str, unit: str) -> str:
    """Per seed both rows share: a seed draws the same sub-trajectories whatever the row, so the rows'
    runs are paired and their differences seed by seed say more than two spreads."""
    import numpy as np

    d = [without[k]["avg"][key] - with_[k]["avg"][key] for k in sorted(with_.keys() & without.keys(), key=int)
         if with_[k].get("avg", {}).get(key) is not None and without[k].get("avg", {}).get(key) is not None]
    if len(d) < 2:
        return ""
    mean = float(np.mean(d))
    return (f"; seed by seed (paired: the same seed draws the same sub-trajectories) lower with it on {sum(x > 0 for x in d)} of {len(d)}, "
            f"{abs(mean):.2f} ± {np.std(d, ddof=1):.2f}{unit} {'lower' if mean > 0 else 'higher'} on average")


def factor_lines(results: dict, factors, table: str = "kitti") -> tuple[list[str], str]:
    """(one line a factor: the two rows' average errors with their spreads and the difference, a
    closing sentence naming the factor that lowers the error most beyond the seeds' spreads), for
    the plan's pairs of rows that differ in one thing."""
    m = results["methods"]
    key, what, unit, _ = HEADLINE[table]
    lines, weighed = [], []
    for f in factors:
        a, b = m.get(f.with_), m.get(f.without)
        if not (a and b and a["seeds"] and b["seeds"]) or a["mean"]["avg"].get(key) is None or b["mean"]["avg"].get(key) is None:
            lines.append(f"{f.factor} ({f.with_} against {f.without}): not measured, a row has no finished run")
            continue
        ta, tb, sa, sb = a["mean"]["avg"][key], b["mean"]["avg"][key], a["std"]["avg"].get(key), b["std"]["avg"].get(key)
        gain = tb - ta
        separated = sa is not None and sb is not None and abs(gain) > sa + sb
        spread = ("one seed, the spread unknown" if sa is None or sb is None else
                  f"the seeds' spreads {'do not overlap' if separated else 'overlap'}")
        fmt = lambda t, s, n: f"{t:.2f}{'' if s is None else f' ± {s:.2f}'}{unit} ({n} seed{'s' * (n > 1)})"
        lines.append(f"{f.factor}: {f.with_} {fmt(ta, sa, len(a['seeds']))} against {f.without} {fmt(tb, sb, len(b['seeds']))}, "
                     f"{abs(gain):.2f}{unit} ({abs(gain) / tb * 100:.0f} %) {'lower' if gain > 0 else 'higher'} with it; {spread}"
                     + _paired(a["seeds"], b["seeds"], key, unit))
        weighed.append((gain, separated, f.factor))
    helps = sorted((w for w in weighed if w[1] and w[0] > 0), reverse=True)
    hurts = [w[2] for w in weighed if w[1] and w[0] < 0]
    if helps:
        close = (f"Of these, {helps[0][2]} lowers the {what} most ({helps[0][0]:.2f}{unit}, beyond the seeds' spreads)"
                 + (f"; {'; '.join(w[2] for w in helps[1:])} also lower{'s' * (len(helps) == 2)} it beyond them" if len(helps) > 1 else "") + ".")
    else:
        close = f"No factor {'lowers' if hurts else 'moves'} the error beyond the seeds' spreads." if weighed else ""
    if hurts:
        close += f" It rises beyond the spreads with {'; and with '.join(hurts)}."
    return lines, close.strip()


def _where(choice: dict) -> str:
    seqs = choice["sequences"]
    return choice["data"] + (f" (sequence{'s' * (len(seqs) > 1)} {', '.join(seqs)})" if seqs else "")


def _rows(choice: dict) -> str:
    return ", ".join(choice["methods"]) if choice["methods"] else "every row"


def held_out_sentence(results: dict) -> str:
    """What the test data decided, from ``results['choices']``: nothing but the numbers, or the
    choices made with them in view, each named. A report without a record of its choices says so."""
    head = ("Every number is computed from the trajectory files listed in results.json, on test sequences that no run trained on or "
            "used to choose a checkpoint (best.ckpt is chosen on the validation data)")
    choices = results.get("choices")
    if choices is None:
        return head + "; its plan recorded no choices, so whether a setting was chosen on them is not known."
    touched = [c for c in choices if c["on_test"]]
    if not touched:
        others = f"the {len(choices)} recorded choices, below, were made on other data" if choices else "the plan records no choice made on results"
        return head + f", and on which no setting was chosen ({others})."
    named = "; ".join(f"{c['what']}: {c['chosen']}, on {_where(c)}, for {_rows(c)}" for c in touched)
    return head + (f"; but {'this choice was' if len(touched) == 1 else f'these {len(touched)} choices were'} made with the test data in view, "
                   f"so the rows they change are not free of it: {named}.")


def choice_lines(results: dict) -> list[str]:
    """One line per recorded choice: what, the value kept and the others tried, where, and whether on the test data."""
    lines = []
    for c in results.get("choices") or []:
        among = f" (also tried: {', '.join(c['among'])})" if c["among"] else ""
        note = f" {c['note']}" if c["note"] else ""
        lines.append(f"{c['what']}: {c['chosen']}{among}; chosen on {_where(c)}{', the test data' if c['on_test'] else ''}; "
                     f"for {_rows(c)}.{note}")
    return lines


def tested_lines(results: dict) -> list[str]:
    """One line per learned method: the checkpoint each seed was tested with (``done.json``'s
    ``tested``): the epoch, the curriculum stage and its alpha, and the validation value that chose it."""
    lines = []
    for name, entry in results["methods"].items():
        parts = []
        for seed, res in entry["seeds"].items():
            t = res.get("tested")
            if not t:
                continue
            value = "" if t.get("monitor_value") is None else f", {t['monitor']} {t['monitor_value']:.4g}"
            stage = "" if t.get("stage") is None else f" (stage {t['stage'] + 1}, alpha {t['alpha']:g}, its epoch {t['epoch_in_stage']})"
            rule = " within the last stage" if t.get("rule") == "final-stage" else ""
            parts.append(f"seed {seed}: {t['file']}{rule} of epoch {t['epoch']}{stage}{value}")
        if parts:
            lines.append(f"{name}: " + "; ".join(parts))
    return lines


def plateau_rows(results: dict, window: int = 20) -> list[list[str]]:
    """Whether each learned row had stopped falling: per seed, the lowest validation t_err reached
    ``window`` epochs before the run's last and at its end (the curves ``results.json`` keeps), and
    the share by which those last epochs lowered it."""
    rows = []
    for name, entry in results["methods"].items():
        per_seed = []
        for seed, res in entry["seeds"].items():
            curve = [c for c in res.get("validation") or [] if c.get("t_err_pct") is not None]
            if len(curve) <= window:
                continue
            best = list(accumulate((c["t_err_pct"] for c in curve), min))
            before, end = best[-1 - window], best[-1]
            per_seed.append((seed, curve[-1]["epoch"] + 1, before, end, 100 * (before - end) / before))
        if per_seed:
            rows.append([name, ", ".join(str(e) for _, e, *_ in per_seed),
                         ", ".join(f"{b:.2f} -> {e:.2f}" for *_, b, e, _ in per_seed),
                         ", ".join(f"{f:.0f}" for *_, f in per_seed)])
    return rows


def _html_table(head, rows) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    trs = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{th}</tr></thead><tbody>{trs}</tbody></table>"


def write_report(blocks: list[tuple], out: Path, title: str) -> tuple[Path, Path]:
    """Blocks ``("h", text)``, ``("p", text)``, ``("ul", [items])``, ``("table", head, rows)``,
    ``("img", path, caption)`` -> ``report.md`` (figures linked) and ``report.html`` (embedded)."""
    md, body = [f"# {title}", ""], [f"<h1>{html.escape(title)}</h1>"]
    for b in blocks:
        kind = b[0]
        if kind == "h":
            md += [f"## {b[1]}", ""]
            body.append(f"<h2>{html.escape(b[1])}</h2>")
        elif kind == "p":
            md += [b[1], ""]
            body.append(f"<p>{html.escape(b[1])}</p>")
        elif kind == "ul":
            md += [f"- {i}" for i in b[1]] + [""]
            body.append("<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in b[1]) + "</ul>")
        elif kind == "table":
            md += markdown_table(b[1], b[2]) + [""]
            body.append(_html_table(b[1], b[2]))
        elif kind == "img":
            path, caption = Path(b[1]), b[2]
            md += [f"![{caption}]({path.relative_to(out).as_posix()})", "", f"*{caption}*", ""]
            data = base64.b64encode(path.read_bytes()).decode()
            cap = html.escape(caption)
            body.append(f'<figure><img src="data:image/png;base64,{data}" alt="{cap}"><figcaption>{cap}</figcaption></figure>')
    style = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}"
             "table{border-collapse:collapse;font-size:13px;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}"
             "td:first-child,th:first-child{text-align:left}th{background:#eee}img{max-width:100%}figcaption{font-style:italic;color:#555}")
    md_path, html_path = out / "report.md", out / "report.html"
    md_path.write_text("\n".join(md) + "\n")
    html_path.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title><style>{style}</style></head>"
                         f"<body>{''.join(body)}</body></html>\n")
    return md_path, html_path
