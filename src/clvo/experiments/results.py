"""``results.json`` from the files finished runs wrote: each run's test trajectories evaluated
exactly as ``clvo metrics --gt <root>/poses --est <run>/test`` does (the devkit's t_err and r_err
in float32; ORB-SLAM3's gapped trajectories with kitti-odom-eval after Sim(3)), then mean and
sample standard deviation over seeds."""

import csv
import json
import platform
import subprocess
from pathlib import Path

import numpy as np

from ..evaluation.kitti_devkit import SegmentErrors
from ..evaluation.report import evaluate_sequences
from ..evaluation.sequences import load_pair
from ..training.logs import csv_logs
from .plan import Plan, choice_records
from .runs import plan_runs

KEYS = ("t_err_pct", "r_err_deg_per_100m", "r_err_deg_per_m")
PATH_KEYS = ("ate_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg")  # for paths too short for the devkit (human motion)
REAL_KEYS = ("ate_rmse_sim3_m", "path_length_ratio")  # for short real clips: the shape after Sim(3), and the metric scale
GPS_KEYS = ("gps_rmse_m", "gps_median_m", "gps_max_m", "gps_scale")  # for data without ground truth (Malaga)


def git_commit() -> str:
    """The commit of the clvo checkout in use (``+dirty`` with uncommitted changes), or
    ``unknown`` outside a git checkout."""
    repo = Path(__file__).resolve().parents[3]
    try:
        head = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        if head.returncode:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True, timeout=10)
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for pkg in ("clvo", "torch", "lightning", "numpy", "opencv-python-headless", "opencv-python", "matplotlib"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            pass
    return out


def evaluate_run(done: dict, test: list[str], result_file: Path | None = None, label: str = "estimate") -> tuple[dict, dict]:
    """({"sequences": {NN: metrics + file paths}, "avg": ...}, arrays for figures) of one run, the
    sequences with ground truth also saved as ``result_file`` (a ``result.zip`` for ``clvo
    compare``) where given. Sequences without ground truth are compared with their GPS track (as
    ``clvo metrics --gps``)."""
    protocol, alignment = done.get("protocol", "devkit"), done.get("alignment", "none")
    gps = done.get("gps", {})
    with_gt = [n for n in test if n not in gps]
    seqs, arrays = {}, {}
    avg = {k: None for k in KEYS + PATH_KEYS + REAL_KEYS}
    pooled = {k: None for k in KEYS}
    if with_gt:
        pairs = [load_pair(n, Path(done["ground_truth"][n]), Path(done["trajectories"][n]), "kitti", "kitti", protocol) for n in with_gt]
        result, arrays = evaluate_sequences(pairs, protocol, alignment)
        if result_file is not None:
            from ..evaluation.result import Result

            Result(result, arrays, {"label": label, "trajectories": {n: done["trajectories"][n] for n in with_gt}}).save(result_file)
        for n in with_gt:
            s = result["sequences"][n]
            seqs[n] = {**{k: s[k] for k in KEYS + PATH_KEYS}, **{k: s.get(k) for k in REAL_KEYS}, "segments": s["segments"],
                       "path_length_m": s["path_length_m"], "trajectory": done["trajectories"][n], "ground_truth": done["ground_truth"][n]}
        avg = {k: result["mean_of_sequences"][k] for k in KEYS + PATH_KEYS}
        for k in REAL_KEYS:
            vals = [seqs[n][k] for n in with_gt if seqs[n][k] is not None]
            avg[k] = float(np.mean(vals)) if vals else None
        pooled = {k: result["pooled"][k] for k in KEYS}
    for n in (n for n in test if n in gps):
        cmp = gps_comparison(done["trajectories"][n], done["times"][n], gps[n])
        s = cmp.summary()
        seqs[n] = {**{k: None for k in KEYS + PATH_KEYS}, "gps_rmse_m": s["rmse_m"], "gps_median_m": s["median_m"], "gps_max_m": s["max_m"],
                   "gps_scale": s["scale"], "gps_positions": s["positions"], "trajectory": done["trajectories"][n], "ground_truth": None,
                   "gps": gps[n], "times": done["times"][n]}
        arrays[n] = {"gps": cmp.gps, "aligned": cmp.aligned}
    if gps:
        for k in GPS_KEYS:
            avg[k] = float(np.mean([seqs[n][k] for n in gps if n in test]))
    return {"sequences": seqs, "avg": avg, "pooled": pooled, "protocol": protocol, "alignment": alignment, "wall_s": done.get("wall_s"),
            "tested": done.get("tested"), "runtime": done.get("runtime"), "trained_on": done.get("trained_on")}, arrays


def gps_comparison(trajectory: str, times: str, gps: str):
    """What ``clvo metrics --gps GPS --est TRAJECTORY --times TIMES`` computes (Sim(3) onto the track)."""
    from ..evaluation.gps import compare_with_gps
    from ..io import FormatError, read_kitti_poses, read_kitti_times
    from ..io.gps import read_gps_track

    positions, stamps = read_kitti_poses(trajectory).positions, read_kitti_times(times)
    if len(positions) != len(stamps):
        raise FormatError(times, None, f"holds {len(stamps)} time stamps for the {len(positions)} poses of {trajectory}")
    return compare_with_gps(positions, stamps, read_gps_track(gps), "7dof")


def _stats(values: list) -> tuple[float | None, float | None]:
    v = [x for x in values if x is not None]
    if not v:
        return None, None
    return float(np.mean(v)), (float(np.std(v, ddof=1)) if len(v) > 1 else None)


def validation_curve(run_dir: Path) -> list[dict]:
    """Per epoch: validation t_err, r_err, loss and the curriculum stage and alpha it trained at,
    from the run's CSV logs (an epoch logged again after a resume: the later row wins)."""
    by_epoch = {}
    for f in csv_logs(run_dir / "csv"):
        with open(f, newline="") as fh:
            rows = list(csv.DictReader(fh))
        for row in rows:
            if row.get("val/t_err_pct") or row.get("val/loss"):
                num = lambda k: float(row[k]) if row.get(k) not in (None, "", "nan") else None
                e = int(row["epoch"])
                by_epoch[e] = {"epoch": e, "t_err_pct": num("val/t_err_pct"), "r_err_deg_per_100m": num("val/r_err_deg_per_100m"), "loss": num("val/loss"),
                               "stage": int(float(row["curriculum/stage"])), "alpha": num("curriculum/alpha")}
    return [by_epoch[e] for e in sorted(by_epoch)]


def collect(plan: Plan, out: str | Path, root: str | None = None) -> tuple[dict, dict]:
    """(results.json's dict, per-method arrays for the figures) from whatever has finished."""
    out = Path(out)
    runs = plan_runs(plan, out)
    methods, arrays = {}, {}
    for m in plan.methods:
        entry = {"kind": m.kind, "group": m.group, "curve": m.curve, "seeds": {}, "missing": [], "not_run": None}
        fig = {"tracks": {}, "segments": [], "curves": {}, "ate_errors": {}, "gps_tracks": {}}
        for r in (r for r in runs if r.method is m):
            if not r.finished():
                if r.not_run_file.is_file():
                    entry["not_run"] = json.loads(r.not_run_file.read_text())["reason"]
                else:
                    entry["missing"].append(r.seed)
                continue
            res, arr = evaluate_run(json.loads(r.done_file.read_text()), plan.data.test, r.dir / "result.zip", f"{m.name} seed{r.seed}")
            entry["seeds"][str(r.seed)] = res
            fig["segments"] += [a["segments"] for a in arr.values() if "segments" in a]
            if not fig["tracks"] and not fig["gps_tracks"]:
                fig["tracks"] = {n: (a["gt"], a["est"]) for n, a in arr.items() if "gt" in a}
                fig["ate_errors"] = {n: a["ate_errors"] for n, a in arr.items() if "gt" in a}
                fig["gps_tracks"] = {n: (a["gps"], a["aligned"]) for n, a in arr.items() if "gps" in a}
            if m.kind == "learned":
                fig["curves"][r.seed] = res["validation"] = validation_curve(r.dir)
        seeds = list(entry["seeds"].values())
        mean, std = {"sequences": {}, "avg": {}}, {"sequences": {}, "avg": {}}
        for n in plan.data.test:
            mean["sequences"][n], std["sequences"][n] = {}, {}
            for k in KEYS + PATH_KEYS + REAL_KEYS + GPS_KEYS:
                mean["sequences"][n][k], std["sequences"][n][k] = _stats([s["sequences"][n].get(k) for s in seeds])
        for k in KEYS + PATH_KEYS + REAL_KEYS + GPS_KEYS:
            mean["avg"][k], std["avg"][k] = _stats([s["avg"].get(k) for s in seeds])
        entry["mean"], entry["std"] = mean, std
        methods[m.name] = entry
        fig["segments"] = SegmentErrors.concatenate(fig["segments"]) if fig["segments"] else None
        arrays[m.name] = fig
    results = {"plan": plan.name, "commit": git_commit(), "versions": versions(), "seeds": list(plan.seeds),
               "data": {"root": root or plan.data.root, "real": plan.data.real, "train": plan.data.train, "val": plan.data.val,
                        "val_from_train": plan.data.val_from_train, "test": plan.data.test, "test_root": plan.data.test_root or None},
               "methods": methods, "choices": choice_records(plan, root)}
    return results, arrays
