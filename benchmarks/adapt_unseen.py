"""``clvo adapt`` on a rendered style the model never trained on: the plain look's demo test
streets (``clvo synth --preset demo --seed 0``, sequences 06 and 07, 250 frames each; a model
trained on ``--preset randomized`` never saw it), three adaptation seeds each. Ground truth is
read only to score the trajectories before and after.

Run: .venv/bin/python benchmarks/adapt_unseen.py [--checkpoint weights/clvo_tiny_synth.ckpt] [--frames 160]
"""

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    ap.add_argument("--data", default=str(ROOT / "runs" / "adapt-unseen"), help="where the demo streets are rendered (once)")
    ap.add_argument("--frames", type=int, default=160, help="frames of each street (the real clips clvo is measured on have 160)")
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()

    from clvo.adaptation.adapt import AdaptConfig, adapt_recording
    from clvo.cli.adapt import trajectory_scores
    from clvo.cli.main import main as clvo
    from clvo.recordings.readers import read_kitti
    from clvo.training.predict import trajectory_from_relative

    data = Path(args.data)
    if not (data / "manifest.json").is_file():
        assert clvo(["synth", "--preset", "demo", "--seed", "0", "--sequences", "06", "07", "--frames", str(args.frames), "--out", str(data),
                     "--no-progress", "--overwrite"]) == 0
    rows, gains = [], []
    for seq in ("06", "07"):
        rec = read_kitti(data, seq, "auto")
        before, after = None, []
        for seed in range(args.seeds):
            res = adapt_recording(args.checkpoint, rec, AdaptConfig(seed=seed), progress=False)
            before = trajectory_scores(rec.poses, trajectory_from_relative(res["before"]))
            after.append(trajectory_scores(rec.poses, trajectory_from_relative(res["after"])))
        ate = np.array([a["ate_sim3_m"] for a in after])
        ratio = np.array([a["path_length_ratio"] for a in after])
        gains.append(before["ate_sim3_m"] / ate.mean())
        rows.append([f"demo street {seq} (plain look)", f"{before['ate_sim3_m']:.3f}", f"{ate.mean():.3f} ± {ate.std(ddof=1):.3f}",
                     f"{before['path_length_ratio']:.3f}", f"{ratio.mean():.3f} ± {ratio.std(ddof=1):.3f}"])
    print_table(f"clvo adapt on an unseen rendered style ({args.frames} frames, {args.seeds} seeds, mean ± sd); {Path(args.checkpoint).name}",
                ["sequence", "ATE Sim(3) m before", "after", "path ratio before", "after"], rows)
    print(f"\nATE before / after: {', '.join(f'{g:.2f}x' for g in gains)}")


if __name__ == "__main__":
    main()
