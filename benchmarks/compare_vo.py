"""Tiny CL-VO from the flow prior, tiny CL-VO from scratch and tiny DeepVO under one budget and
several seeds, on test sequences no run trained or validated on (the protocol of issue 10).

Each run is ``clvo train`` (best.ckpt chosen on the config's validation sequences) then
``clvo eval`` on the test sequences; the table gives the pooled devkit t_err and r_err, mean and
sample standard deviation over seeds. Finished runs are reused when the command is repeated.

Run: .venv/bin/python benchmarks/compare_vo.py --data runs/synth-demo --seeds 0 1 2 --jobs 2 \
        --budget data.per_sequence=50 curriculum.max_epochs=8
"""

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PRIOR = "weights/flownet2css_tiny_synth.pth.tar"
METHODS = {
    "DeepVO": ("configs/deepvo_demo.yaml", []),
    "CL-VO from scratch": ("configs/clvo_demo.yaml", ["flownet2_css=''"]),
    "CL-VO from the prior (fine-tuned)": ("configs/clvo_demo.yaml", [f"flownet2_css={PRIOR}"]),
    "CL-VO from the prior (frozen flow)": ("configs/clvo_demo.yaml", [f"flownet2_css={PRIOR}", "model.freeze_flow=true"]),
}


def slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name.lower()).strip("_")


def run_one(method: str, seed: int, args) -> dict:
    config, extra = METHODS[method]
    out = Path(args.out) / slug(method) / f"seed{seed}"
    ev = out / "test_eval"
    if not (ev / "metrics.json").exists():
        env = dict(os.environ, OMP_NUM_THREADS=str(args.threads), MKL_NUM_THREADS=str(args.threads))
        clvo = [sys.executable, "-m", "clvo.cli.main"]
        ov = [f"data.root={args.data}", f"out={out}", f"seed={seed}", "progress=false", "accelerator=cpu", "devices=1", *extra, *args.budget]
        t0 = time.time()
        resume = ["--resume"] if (out / "checkpoints" / "last.ckpt").exists() else []
        log = open(Path(args.out) / f"{slug(method)}_seed{seed}.log", "a")
        subprocess.run([*clvo, "train", *resume, "--config", config, *ov], cwd=ROOT, env=env, check=True, stdout=log, stderr=subprocess.STDOUT)
        subprocess.run([*clvo, "eval", "--checkpoint", str(out / "checkpoints" / "best.ckpt"), "--data", args.data, "--sequences", *args.test,
                        "--out", str(ev), "--no-plots"], cwd=ROOT, env=env, check=True, stdout=log, stderr=subprocess.STDOUT)
        (out / "wall_s.txt").write_text(f"{time.time() - t0:.0f}\n")
    m = json.loads((ev / "metrics.json").read_text())
    return {"method": method, "seed": seed, "t_err_pct": m["pooled"]["t_err_pct"], "r_err_deg_per_100m": m["pooled"]["r_err_deg_per_100m"],
            "wall_s": float((out / "wall_s.txt").read_text()) if (out / "wall_s.txt").exists() else float("nan"),
            "sequences": {k: v["t_err_pct"] for k, v in m["sequences"].items()}}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default="runs/synth-demo")
    ap.add_argument("--test", nargs="+", default=["06", "07"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--methods", nargs="+", default=list(METHODS))
    ap.add_argument("--budget", nargs="*", default=[], help="key=value overrides applied to every run (the common budget)")
    ap.add_argument("--out", default="runs/compare_vo")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    Path(args.out).mkdir(parents=True, exist_ok=True)
    tasks = [(m, s) for s in args.seeds for m in args.methods]
    with ThreadPoolExecutor(args.jobs) as pool:  # one failed run must not cancel the others
        futures = [pool.submit(run_one, m, s, args) for m, s in tasks]
    results, failed = [], []
    for (m, s), f in zip(tasks, futures):
        try:
            results.append(f.result())
        except subprocess.CalledProcessError as exc:
            failed.append(f"{m} seed {s}: {exc}")
    for line in failed:
        print(f"failed (see its log in {args.out}): {line}")
    args.methods = [m for m in args.methods if any(r["method"] == m for r in results)]
    (Path(args.out) / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    rows = []
    for m in args.methods:
        rs = [r for r in results if r["method"] == m]
        t = np.array([r["t_err_pct"] for r in rs])
        r = np.array([r["r_err_deg_per_100m"] for r in rs])
        sd = (lambda a: a.std(ddof=1) if len(a) > 1 else float("nan"))
        rows.append([m, f"{t.mean():.2f} ± {sd(t):.2f}", ", ".join(f"{v:.2f}" for v in t), f"{r.mean():.2f} ± {sd(r):.2f}",
                     f"{np.mean([x['wall_s'] for x in rs]) / 60:.1f}"])
    print(f"\ntest sequences {' '.join(args.test)} of {args.data}; seeds {args.seeds}; budget {' '.join(args.budget) or 'the configs'}")
    print("| method | t_err % (mean ± sd) | t_err per seed | r_err deg/100 m | min / run |")
    print("|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
