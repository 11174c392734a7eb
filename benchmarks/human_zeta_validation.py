"""How the human plan's rotation weight was chosen: zeta (Eq. 6) for the rendered helmet-camera
walks, scored on the validation walk 05 only, never on the test walks 06-07.

The paper gives zeta = 0.001 for its human-motion data without saying its pose units; on clvo's
pose vectors (metres, radians) a walk's frame-to-frame rotation (a few degrees) and translation (a
quarter metre) are of one size, so zeta = 0.001 leaves rotation out of the loss. Each row of the
plan (CL-VO with its frozen prior, DeepVO; ``--rows deepvo-gacl``: DeepVO (GA-CL), which the plan gives
DeepVO's zeta) is trained as ``clvo reproduce`` trains it, one seed,
with each zeta, and its best checkpoint (chosen on 05's validation loss, as in the plan) is run on
05: ATE without alignment and the frame-to-frame RPE, the plan's table.

The choice was made with ``--rule best`` (the best checkpoint over all stages: for GA-CL on the
validation loss, always an alpha = 1 one); the plan now tests its GA-CL rows with ``final-stage``.

Run: .venv/bin/python benchmarks/human_zeta_validation.py [--rows clvo deepvo deepvo-gacl] [--zetas 0.001 1 10 100] [--rule best]
(``clvo reproduce --plan configs/reproduce/human.yaml --prepare`` renders the walks first; each
run takes 3-12 min here at 20 epochs a stage, two can share the two cores: one process per row)
"""

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLVO = str(Path(sys.executable).with_name("clvo"))
PLAN = ROOT / "configs" / "reproduce" / "human.yaml"
ROWS = {"clvo": "CL-VO (GA-CL, frozen flow prior)", "deepvo": "DeepVO", "deepvo-gacl": "DeepVO (GA-CL)"}  # the plan's rows swept, by name
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def run(row: str, zeta: str, data: Path, out: Path, epochs: int, seed: int, rule: str) -> dict:
    """Train (or resume) one row at one zeta and score its best checkpoint on the validation walk.
    The row's config and overrides are the plan's; zeta, the budget and the rule are set after them."""
    from clvo.experiments.plan import load_plan

    method = next(m for m in load_plan(PLAN).methods if m.name == ROWS[row])
    d = out / f"{row}_zeta{zeta}_seed{seed}" if rule == "best" else out / f"{row}_zeta{zeta}_seed{seed}_{rule}"
    score = d / "val05" / "metrics.json"
    if not score.exists():
        if not (d / "done.json").exists():
            resume = ["--resume"] if (d / "checkpoints").is_dir() else []
            subprocess.run([CLVO, "train", "--config", method.config, *resume, *method.overrides, f"loss.zeta={zeta}", f"data.root={data}",
                            f"curriculum.max_epochs={epochs}", f"checkpoint_rule={rule}", f"seed={seed}", f"out={d}", "progress=false"], cwd=ROOT, check=True)
        subprocess.run([CLVO, "eval", "--checkpoint", str(d / "checkpoints" / "best.ckpt"), "--data", str(data), "--sequences", "05",
                        "--out", str(d / "val05"), "--no-plots", "--no-progress", "--overwrite"], cwd=ROOT, check=True)
    return json.loads(score.read_text())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", nargs="+", default=["clvo", "deepvo"], choices=list(ROWS))
    ap.add_argument("--zetas", nargs="+", default=["0.001", "1", "10", "100"])
    ap.add_argument("--data", default=str(ROOT / "runs" / "human" / "data"))
    ap.add_argument("--out", default=str(ROOT / "runs" / "human-zeta"))
    ap.add_argument("--epochs", type=int, default=5, help="epochs per curriculum stage (the plan's budget)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rule", default="best", choices=["best", "final-stage"], help="which best.ckpt is scored (checkpoint_rule)")
    args = ap.parse_args()
    data = Path(args.data)
    if not (data / "poses" / "05.txt").exists():
        sys.exit(f"{data} has no walk 05: render it first (clvo reproduce --plan configs/reproduce/human.yaml --prepare)")
    rows = []
    for row in args.rows:
        for z in args.zetas:
            m = run(row, z, data, Path(args.out), args.epochs, args.seed, args.rule)["sequences"]["05"]
            rows.append([ROWS[row], z, f"{m['ate_rmse_m']:.3f}", f"{m['rpe_trans_rmse_m']:.4f}", f"{m['rpe_rot_rmse_deg']:.3f}"])
            print(rows[-1], flush=True)
    title = f"validation walk 05, seed {args.seed}, {args.epochs} epochs a stage, checkpoint_rule {args.rule}"
    print_table(title, ["row", "zeta", "ATE m", "RPE m/frame", "RPE deg/frame"], rows)


if __name__ == "__main__":
    main()
