"""All metrics of a set of sequences, as the ``metrics.json`` layout that other tools rely on.

``{"protocol", "precision", "alignment", "sequences": {name: {...}}, "pooled": {...},
"mean_of_sequences": {...}}``. ``pooled`` averages over all segments of all sequences (the
devkit's ``stats.txt``); ``mean_of_sequences`` averages the per-sequence numbers (the paper's
'avg' row).
"""

import json
import math
from pathlib import Path

import numpy as np

from . import kitti_odom_eval
from .absolute import ATE_ALIGNMENTS, collapse_warning, path_length_ratio, position_errors
from .align import align_trajectory
from .kitti_devkit import SegmentErrors, errors_by_length, errors_by_speed, mean_errors, segment_errors, trajectory_distances
from .relative import frame_pairs, rpe
from .sequences import SequencePair

DEG = 180.0 / math.pi
NO_SEGMENT_NOTE = "shorter than 100 m of path: no KITTI segment, so no t_err/r_err"


def _err_fields(m: tuple[float, float] | None, n: int) -> dict:
    if m is None:
        return {"t_err_pct": None, "r_err_deg_per_100m": None, "r_err_deg_per_m": None, "segments": n}
    t, r = m
    return {"t_err_pct": t * 100.0, "r_err_deg_per_100m": r * DEG * 100.0, "r_err_deg_per_m": r * DEG, "segments": n}


def _in_report_units(rows: list[dict]) -> list[dict]:
    """Per-length or per-speed rows with t_err in % and r_err in deg / 100 m."""
    for row in rows:
        t, r = row.pop("t_err"), row.pop("r_err")
        row["t_err_pct"] = None if t is None else t * 100.0
        row["r_err_deg_per_100m"] = None if r is None else r * DEG * 100.0
    return rows


def evaluate_sequence(pair: SequencePair, protocol: str = "devkit", alignment: str = "none", precision: str = "float32") -> tuple[dict, SegmentErrors, dict]:
    """Metrics of one sequence; also its segments (for pooling) and arrays for plots."""
    gt, est = pair.gt.poses, pair.est.poses
    if protocol == "kitti-odom-eval":
        r = kitti_odom_eval.evaluate(gt, est, pair.est.frame_ids, alignment)
        seg = r.segments
        m = None if r.t_err_pct is None else (r.t_err_pct / 100.0, r.r_err_deg_per_100m / 100.0 / DEG)
        gt_used, est_used = r.gt, r.est
        est_raw = r.rebased
        extra = {"ate_m": r.ate_m, "rpe_mean_m": r.rpe_m, "rpe_mean_deg": r.rpe_deg}
        aligned_transform = r.alignment
    elif protocol == "devkit":
        est_used, aligned_transform = align_trajectory(est, gt, alignment)
        gt_used, est_raw = gt, est
        seg = segment_errors(gt, est_used, precision=precision)
        m = mean_errors(seg)
        extra = {}
    else:
        raise ValueError(f"protocol must be 'devkit' or 'kitti-odom-eval', got {protocol!r}")

    out = {"frames": len(est_used)}
    out.update(_err_fields(m, len(seg)))
    out["path_length_m"] = float(trajectory_distances(gt_used, "float64")[-1])
    errors = position_errors(gt_used, est_used)
    out["ate_rmse_m"] = float(np.sqrt(np.mean(errors**2)))
    by_ate = {name: align_trajectory(est_raw, gt_used, mode)[0] for name, mode in ATE_ALIGNMENTS.items()}  # of the estimate as given (evo_ape)
    for name, aligned in by_ate.items():
        out[f"ate_rmse_{name}_m"] = float(np.sqrt(np.mean(position_errors(gt_used, aligned) ** 2)))
    out["path_length_ratio"] = path_length_ratio(gt_used, est_raw)
    warnings = []
    if alignment in ("scale", "scale_7dof", "7dof"):
        warnings.append(collapse_warning(gt_used, est_used, f"the {alignment} alignment (scale {aligned_transform['scale']:.4g})"))
    if alignment != "7dof":
        warnings.append(collapse_warning(gt_used, by_ate["sim3"], "the Sim(3) alignment of ate_rmse_sim3_m"))
    warnings = [w for w in warnings if w]
    if warnings:
        out["warnings"] = warnings
    if protocol == "kitti-odom-eval":
        ids = pair.est.frame_ids if pair.est.frame_ids is not None else np.arange(len(est_used))
        consecutive = np.flatnonzero(np.diff(ids) == 1)
        pairs = np.stack([consecutive, consecutive + 1], axis=1)
    else:
        pairs = frame_pairs(len(est_used), 1)
    r = rpe(gt_used, est_used, pairs)
    out["rpe_trans_rmse_m"] = r.trans_rmse
    out["rpe_rot_rmse_deg"] = r.rot_rmse
    out.update(extra)
    out["alignment"] = aligned_transform
    out["by_length"] = _in_report_units(errors_by_length(seg))
    if protocol == "devkit":
        out["by_speed"] = _in_report_units(errors_by_speed(seg))
    notes = [n for n in (pair.note, NO_SEGMENT_NOTE if len(seg) == 0 else None) if n]
    if notes:
        out["note"] = "; ".join(notes)
    arrays = {"gt": gt_used, "est": est_used, "ate_errors": errors, "segments": seg}
    return out, seg, arrays


def evaluate_sequences(pairs: list[SequencePair], protocol: str = "devkit", alignment: str = "none", precision: str = "float32"):
    """Returns (metrics dict in the ``metrics.json`` layout, per-sequence arrays for plots)."""
    if protocol == "kitti-odom-eval":
        precision = "float64"
    seqs, segs, arrays = {}, [], {}
    for pair in pairs:
        seqs[pair.name], seg, arrays[pair.name] = evaluate_sequence(pair, protocol, alignment, precision)
        segs.append(seg)
    pooled_seg = SegmentErrors.concatenate(segs)
    pooled = _err_fields(mean_errors(pooled_seg), len(pooled_seg))
    pooled["by_length"] = _in_report_units(errors_by_length(pooled_seg))
    keys = ["t_err_pct", "r_err_deg_per_100m", "r_err_deg_per_m", "ate_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"]
    if protocol == "kitti-odom-eval":
        keys += ["rpe_mean_m", "rpe_mean_deg"]
    mean = {}
    for k in keys:
        vals = [s[k] for s in seqs.values() if s[k] is not None]
        mean[k] = float(np.mean(vals)) if vals else None
    mean["sequences"] = sum(s["t_err_pct"] is not None for s in seqs.values())
    result = {
        "protocol": protocol,
        "precision": precision,
        "alignment": alignment,
        "sequences": seqs,
        "pooled": pooled,
        "mean_of_sequences": mean,
    }
    return result, arrays


def _fmt(v, digits=4) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def table_rows(result: dict) -> list[list[str]]:
    """Header and rows shared by the terminal table and ``metrics.md``."""
    mean_rpe = result["protocol"] == "kitti-odom-eval"
    rpe_keys = ("rpe_mean_m", "rpe_mean_deg") if mean_rpe else ("rpe_trans_rmse_m", "rpe_rot_rmse_deg")
    kind = "mean" if mean_rpe else "RMSE"
    head = ["seq", "t_err (%)", "r_err (deg/100m)", "r_err (deg/m)", "segments", "path (m)", "ATE RMSE (m)", f"RPE {kind} (m)", f"RPE {kind} (deg)"]
    rows = [head]
    for name, s in result["sequences"].items():
        rows.append([name, _fmt(s["t_err_pct"]), _fmt(s["r_err_deg_per_100m"]), _fmt(s["r_err_deg_per_m"], 5), str(s["segments"]),
                     _fmt(s["path_length_m"], 1), _fmt(s["ate_rmse_m"], 3), _fmt(s[rpe_keys[0]], 4), _fmt(s[rpe_keys[1]], 4)])
    p, m = result["pooled"], result["mean_of_sequences"]
    rows.append(["pooled (devkit stats.txt)", _fmt(p["t_err_pct"]), _fmt(p["r_err_deg_per_100m"]), _fmt(p["r_err_deg_per_m"], 5), str(p["segments"]), "",
                 "", "", ""])
    rows.append(["mean of sequences (paper avg)", _fmt(m["t_err_pct"]), _fmt(m["r_err_deg_per_100m"]), _fmt(m["r_err_deg_per_m"], 5), "", "",
                 _fmt(m["ate_rmse_m"], 3), _fmt(m[rpe_keys[0]], 4), _fmt(m[rpe_keys[1]], 4)])
    return rows


def format_table(result: dict) -> str:
    rows = table_rows(result)
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    lines.insert(len(lines) - 2, "-" * len(lines[0]))
    notes = [f"{n}: {s['note']}" for n, s in result["sequences"].items() if s.get("note")]
    notes += [f"warning, {n}: {w}" for n, s in result["sequences"].items() for w in s.get("warnings", [])]
    return "\n".join(lines + notes)


def markdown_table(head: list[str], rows: list[list[str]]) -> list[str]:
    """The lines of a Markdown table (``metrics.md``, ``clvo reproduce``'s ``report.md``)."""
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head), *("| " + " | ".join(r) + " |" for r in rows)]


def markdown(result: dict) -> str:
    rows = table_rows(result)
    md = [f"# Trajectory metrics ({result['protocol']} protocol, alignment {result['alignment']}, {result['precision']})", ""]
    md += markdown_table(rows[0], rows[1:])
    md.append("")
    md.append("t_err and r_err: KITTI segments of 100..800 m starting every 10th frame. ATE: RMSE of positions after the "
              "alignment above. RPE: over consecutive frames (RMSE; a mean in the kitti-odom-eval protocol, as that tool reports).")
    for n, s in result["sequences"].items():
        if s.get("note"):
            md.append(f"- {n}: {s['note']}")
        md += [f"- **warning**, {n}: {w}" for w in s.get("warnings", [])]
    return "\n".join(md) + "\n"


def write_report(result: dict, out_dir: str | Path) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result, indent=2) + "\n")
    (out / "metrics.md").write_text(markdown(result))
    return [out / "metrics.json", out / "metrics.md"]
