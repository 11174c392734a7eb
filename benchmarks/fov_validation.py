"""How the shipped model meets a camera whose field of view it never trained on: the validation
replays of ``adapt_validation.py`` (the first 160 poses of KITTI 00, 02, 03, 04, 05, 07, 09 and 10,
the same randomized looks and seeds) rendered again with ``clvo synth --fov`` at each of ``--fovs``,
and scored before any adaptation with the checkpoint's frames made each candidate way
(``recordings.frames.FrameSpec``: ``data.fov`` the trained range, ``data.fov_to`` where a camera
outside it is brought, ``data.fov_pad`` a narrower camera's border). With ``--heldout``, four
randomized streets never rendered before (seed 7100) at 55 and 120 degrees, for the chosen way and
none. Ground truth only scores. weights/clvo_tiny_synth.md has the rule that chose among them.

Run: .venv/bin/python benchmarks/fov_validation.py [--fovs 60 110] [--heldout]
(rendering takes about 30 s a field of view, scoring about 8 s a candidate and field of view here)
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402
from adapt_validation import ROOT, SHARED, render, summary  # noqa: E402
from shipped_validation import render_streets, scores  # noqa: E402

CANDIDATES = {"its own": "own", "none": None, "bound, reflect": ("bound", "reflect"), "bound, constant": ("bound", "constant"),
              "middle, reflect": ("middle", "reflect"), "middle, constant": ("middle", "constant"),
              "bound, none": ("bound", "none"), "middle, none": ("middle", "none")}


def trained_range() -> tuple[float, float]:
    """Degrees across of the randomized look's narrowest and widest camera (``synth.look.FOCAL_RANGE``),
    at the model's input (the renders are its 3:1 aspect)."""
    from clvo.synth.generate import focal_scale_fov
    from clvo.synth.look import FOCAL_RANGE

    return round(focal_scale_fov(FOCAL_RANGE[1]), 1), round(focal_scale_fov(FOCAL_RANGE[0]), 1)


def candidate(checkpoint: str, out: Path, name: str, way, fov_range) -> str:
    """``checkpoint`` with its config's frame options set the candidate's way (a file under ``out``;
    ``none``: every camera as it is, whatever the checkpoint says; ``its own``: as its config says)."""
    import torch

    if way == "own":
        return checkpoint
    ck = torch.load(checkpoint, map_location="cpu", weights_only=False)
    data = ck["clvo"]["config"]["data"]
    if way is None:
        data.update(fov=None)
    else:
        data.update(fov=list(fov_range), fov_to=way[0], fov_pad=way[1])
    path = out / "candidates" / (name.replace(", ", "-") + ".ckpt")
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(ck, path)
    return str(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(ROOT / "weights" / "clvo_tiny_synth.ckpt"))
    ap.add_argument("--data", default=str(ROOT / "runs" / "fov-val"), help="where the renders go (once)")
    ap.add_argument("--fovs", nargs="*", default=["60", "110"], help="degrees across of the renders' cameras")
    ap.add_argument("--seeds", default="20", help="replay NN's look from seed SEEDS+NN (20: adapt_validation.py's; 21: round 2's)")
    ap.add_argument("--range", nargs=2, type=float, help="the trained range (default: the randomized look's, 69.3 94.4)")
    ap.add_argument("--only", nargs="+", choices=list(CANDIDATES), default=[c for c in CANDIDATES if c != "its own"])
    ap.add_argument("--heldout", action="store_true", help="also the streets of seed 7100 at 55 and 120 degrees")
    args = ap.parse_args()
    if not SHARED.is_dir():
        sys.exit(f"{SHARED} is missing: the replays follow KITTI's ground-truth poses from ../shared/data")
    from clvo.recordings.readers import read_kitti

    out = Path(args.data)
    fov_range = tuple(args.range) if args.range else trained_range()
    sets = {}
    for fov in args.fovs:
        root = out / (fov if args.seeds == "20" else f"{fov}-seeds{args.seeds}")
        sets[f"replays at {fov}"] = {n: read_kitti(root / n, n, "auto") for n in render(root, 160, ("--fov", fov), args.seeds)}
    if args.heldout:
        for fov in ("55", "120"):
            root = out / f"streets-{fov}"
            sets[f"streets at {fov}"] = {n: read_kitti(root, n, "auto") for n in render_streets(root, 7100, "--fov", fov)}
    rows = []
    for name in args.only:
        ck = candidate(args.checkpoint, out, name, CANDIDATES[name], fov_range)
        per = {title: summary(scores(ck, recs)) for title, recs in sets.items()}
        ate = np.mean([m["mean"] for m in per.values()])
        logr = np.mean([m["log_ratio"] for m in per.values()])
        rows.append([name, f"{ate:.3f}", f"{logr:.3f}", *(f"{m['mean']:.3f} / {' '.join(f'{r:.2f}' for r in m['ratios'])}" for m in per.values())])
        print(" | ".join(rows[-1]), flush=True)
    print_table(f"{Path(args.checkpoint).name}, trained range {fov_range[0]}-{fov_range[1]} degrees, before adaptation (160 frames)",
                ["frames of a camera outside it", "mean ATE Sim(3) m", "mean |log path ratio|",
                 *(f"{t}: mean ATE / path ratios" for t in sets)], rows)


if __name__ == "__main__":
    main()
