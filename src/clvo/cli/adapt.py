"""``clvo adapt``: fine-tune a trained CL-VO on a camera's own unlabeled frames (no poses needed)."""

import argparse

from ..adaptation.config import AdaptConfig
from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier
from .sources import add_shorthand_sources, add_source_options, apply_shorthand_sources, camera_height, read_source

HELP = "fine-tune a trained CL-VO on unlabeled frames of the target camera (self-supervised: flow, epipolar and road losses)"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("adapt", help=HELP, description=HELP + ". Writes DIR/adapted.ckpt (for clvo infer and eval), DIR/adapt.json and "
                       "the trajectories before and after (DIR/before.txt, DIR/after.txt); ground truth, where the recording has it, "
                       "is only reported.", formatter_class=HelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a CL-VO checkpoint (clvo train's best.ckpt, or weights/clvo_tiny_synth.ckpt)")
    add_shorthand_sources(p)
    p.add_argument("--out", required=True, metavar="DIR", help="folder for adapted.ckpt, adapt.json and the trajectories")
    p.add_argument("--camera-height", default="1.65", metavar="METRES",
                   help="the camera's height above the road, which fixes the metric scale; 'none' for handheld data "
                   "(no road term: rotation and direction adapt, the model's speed is kept)")
    p.add_argument("--passes", type=float, default=AdaptConfig.passes,
                   help="how often each pair is in a step's stretch of up to 64 pairs: 240 steps on a clip of up to 65 frames, 597 on 160")
    p.add_argument("--steps", type=int, default=None, help="optimiser steps, in place of --passes")
    p.add_argument("--flow", default="dis", choices=["dis", "cascade"],
                   help="flow of the correspondences: OpenCV DIS at twice the model's input size, or the model's own cascade")
    p.add_argument("--cascade-steps", type=int, default=AdaptConfig.cascade_steps,
                   help="first adapt the cascade's flow for this many steps with the census and photometric losses (0: the cascade stays as trained)")
    p.add_argument("--cascade-lr", type=float, default=AdaptConfig.cascade_lr, help="Adam's learning rate for the cascade")
    p.add_argument("--fit-tilt", action="store_true",
                   help="fit the road's pitch and roll under the camera (default: the pitch from the direction of travel, no roll)")
    p.add_argument("--level", action="store_true", help="take the camera as level over the road (no pitch from the direction of travel)")
    p.add_argument("--no-road-align", action="store_true",
                   help="read the road's motion off the flow, not off one homography a pair aligned on the road's pixels")
    p.add_argument("--lr", type=float, default=AdaptConfig.lr, help="Adam's learning rate for the LSTM and regressor")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampled correspondences and stretches")
    p.add_argument("--device", default="auto", help="torch device of the model: auto (CUDA where present), cpu, cuda, cuda:N, mps")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_overwrite(p, "the adapted checkpoint, log and trajectories")
    add_source_options(p, required=False)
    p.set_defaults(fps=None)
    return p


def run(args) -> int:
    import json
    import sys
    from pathlib import Path

    from ..adaptation.adapt import adapt_recording
    from ..io import write_kitti_poses
    from ..models.device import resolve_device
    from ..training.checkpoint import export_checkpoint
    from ..training.predict import trajectory_from_relative

    if args.steps is not None and args.steps < 1:
        raise ValueError(f"--steps must be at least 1, got {args.steps}")
    if args.passes <= 0:
        raise ValueError(f"--passes must be above 0, got {args.passes}")
    if args.cascade_steps < 0:
        raise ValueError(f"--cascade-steps must be 0 or more, got {args.cascade_steps}")
    cfg = AdaptConfig(steps=args.steps or 0, passes=args.passes, lr=args.lr, camera_height=camera_height(args.camera_height), seed=args.seed,
                      flow=args.flow, fit_tilt=args.fit_tilt, road_tilt="level" if args.fit_tilt or args.level else "travel",
                      road_align=not args.no_road_align, cascade_steps=args.cascade_steps, cascade_lr=args.cascade_lr)
    device = resolve_device(args.device)  # before any frame is read
    out = Path(args.out)
    if out.is_file():
        raise FileExistsError(f"--out {out} is a file; give a folder")
    refuse_earlier([out / n for n in ("adapted.ckpt", "adapt.json", "before.txt", "after.txt")], args.overwrite)
    apply_shorthand_sources(args)
    rec = read_source(args)  # the losses need the intrinsics: a video or a folder must say them (--fov, --intrinsics)
    res = adapt_recording(args.checkpoint, rec, cfg, progress=not args.no_progress, device=device)
    log = res["log"]
    for note in (log.get("field_of_view"), log.get("exposure")):
        if note:
            print(f"note: {note}", file=sys.stderr)
    before, after = trajectory_from_relative(res["before"]), trajectory_from_relative(res["after"])
    out.mkdir(parents=True, exist_ok=True)
    write_kitti_poses(out / "before.txt", before)
    write_kitti_poses(out / "after.txt", after)
    if rec.poses is not None:
        log["ground_truth"] = {"before": trajectory_scores(rec.poses, before), "after": trajectory_scores(rec.poses, after)}
    state = {k: v.cpu() for k, v in res["model"].state_dict().items()}  # a checkpoint loads on any machine
    # float32 whatever the source: the adapted weights are off a float16 checkpoint's grid (a cascade step at 1e-4 is below it)
    export_checkpoint(args.checkpoint, out / "adapted.ckpt", half=False, state=state, adapted=log)
    (out / "adapt.json").write_text(json.dumps(log, indent=2) + "\n")
    lb, la = log["loss_before"], log["loss_after"]
    print(f"adapted on {log['frames']} frames ({log['steps']} steps) in {log['wall_s']:.0f} s: loss {lb['total']:.4f} -> {la['total']:.4f}; "
          f"wrote {out / 'adapted.ckpt'}")
    if "ground_truth" in log:
        b, a = log["ground_truth"]["before"], log["ground_truth"]["after"]
        print(f"against the recording's ground truth (reported only): ATE(Sim3) {b['ate_sim3_m']:.3f} -> {a['ate_sim3_m']:.3f} m, "
              f"path-length ratio {b['path_length_ratio']:.3f} -> {a['path_length_ratio']:.3f}")
    return 0


def trajectory_scores(gt, est) -> dict:
    """ATE after Sim(3) and the path-length ratio before alignment, of (N, 4, 4) poses."""
    from ..evaluation.absolute import ate, path_length_ratio

    return {"ate_sim3_m": round(ate(gt, est, "sim3")[0], 4), "path_length_ratio": round(path_length_ratio(gt, est) or float("nan"), 4)}
