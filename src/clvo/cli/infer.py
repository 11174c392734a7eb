"""``clvo infer``: stream a folder of images, a video or a recording of any layout through a trained model."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier
from .sources import add_shorthand_sources, add_source_options, apply_shorthand_sources, read_source

REFINE_STEPS = 100  # --refine: chosen on the rendered validation replays (adaptation.pose_refinement)
HELP = "estimate the trajectory of an image folder or a video with a trained model"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("infer", help=HELP, description=HELP + " (streaming: constant memory, any length)",
                       formatter_class=HelpFormatter)
    p.add_argument("--checkpoint", required=True, help="a clvo train checkpoint (checkpoints/best.ckpt), or an .onnx file of clvo export")
    add_shorthand_sources(p)
    p.add_argument("--out", required=True, metavar="FILE", help="trajectory file to write")
    p.add_argument("--out-format", "--format", dest="format", default="kitti", choices=["kitti", "tum"],
                   help="format of the written file: KITTI poses, or TUM lines with the frames' time stamps")
    add_source_options(p, required=False)
    p.add_argument("--camera-height", default="none", metavar="METRES",
                   help="a camera on a car this many metres above the road: each step's length read off the road's motion, the model's "
                        "rotation and direction kept (needs the intrinsics; reads the whole clip first: 51 frames in about 11 s here, "
                        "20 with --refine); 'none': the model's own scale")
    p.add_argument("--refine", action="store_true",
                   help="refine each pair's rotation and direction on the flow between its frames (the epipolar error of DIS's "
                        f"correspondences, {REFINE_STEPS} Adam steps from the model's pose; reads the whole clip first)")
    add_runtime_options(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_overwrite(p, "the trajectory file")
    p.set_defaults(fps=None)
    return p


def add_runtime_options(p) -> None:
    p.add_argument("--device", default="auto", help="torch device: auto (CUDA where present), cpu, cuda, cuda:N, mps")
    p.add_argument("--runtime", default="torch", choices=["torch", "onnx"],
                   help="onnx: ONNX Runtime on the CPU (pip install '.[onnx]'), about 2x PyTorch's pairs a second here; a .ckpt is "
                        "exported first (clvo export does it once); an .onnx --checkpoint always runs on it")


def load_model(args):
    """(stepper with reset/step, its Normalizer, the run's config, torch device of its input)."""
    from pathlib import Path

    import torch

    from ..training.checkpoint import load_trained
    from ..training.subtrajectories import Normalizer

    if Path(args.checkpoint).suffix == ".onnx" or args.runtime == "onnx":
        from ..inference import load_onnx, onnx_of, require_cpu

        require_cpu(args.device)
        if Path(args.checkpoint).suffix == ".onnx":
            vo, meta = load_onnx(args.checkpoint)
            return vo, Normalizer.from_state(meta["normalizer"]), meta["config"], torch.device("cpu")
        model, norm, cfg = load_trained(args.checkpoint, "cpu")
        return onnx_of(model, norm.state(), cfg), norm, cfg, torch.device("cpu")
    model, norm, cfg = load_trained(args.checkpoint, args.device)
    return model, norm, cfg, next(model.parameters()).device


def frames_from(args, spec):
    """Yields (time stamp, (H, W, 3) uint8 RGB) one frame at a time, undistorted and cropped as the
    recording says, made as the checkpoint's ``FrameSpec`` says. A folder or video whose intrinsics
    are not given (``--fov``, ``--intrinsics``) is taken as it is, whatever fields of view the model
    knows (``data.fov``), and a note says so."""
    import dataclasses
    import sys

    from ..recordings.convert import FramePipeline
    from ..recordings.frames import exposure_note, fov_note, model_frames

    apply_shorthand_sources(args)
    unknown = (args.recording or [""])[0] in ("folder", "video", "mocap") and not args.fov and not args.intrinsics
    if unknown and spec.fov is not None:
        lo, hi = spec.fov
        print(f"note: no --fov or --intrinsics, so the frames are used as they come; this model trained on cameras {lo:g}-{hi:g} "
              "degrees across, and with --fov it cuts a wider camera's centre to that range", file=sys.stderr)
        spec = dataclasses.replace(spec, fov=None)
    rec = read_source(args, fov_default=60.0)
    pipe = FramePipeline(rec.camera, rec.crop)
    if note := fov_note(spec, pipe.camera):
        print(f"note: {note}", file=sys.stderr)
    if spec.exposure is not None:
        frames = rec.frames.frames()
        first = next(frames, None)
        frames.close()
        if first is not None and (note := exposure_note(spec, pipe(*first), pipe.camera.K)):
            print(f"note: {note}", file=sys.stderr)
    yield from model_frames(rec, spec, pipe)


def pose_line(pose, stamp: float, fmt: str) -> str:
    """One line of a KITTI (3x4 row-major) or TUM (stamp, position, quaternion x y z w) trajectory file."""
    from ..geometry.np_se3 import matrix_to_quat_xyzw

    if fmt == "kitti":
        return " ".join(f"{v:.9e}" for v in pose[:3].ravel()) + "\n"
    q = matrix_to_quat_xyzw(pose[None, :3, :3])[0]
    return f"{stamp:.6f} " + " ".join(f"{v:.9e}" for v in (*pose[:3, 3], *q)) + "\n"


def geometric(args, out, height: float | None) -> int:
    """``--camera-height``, ``--refine``: the whole clip's poses corrected by the frames' geometry (``adaptation.geometric``)."""
    import sys

    from ..adaptation.config import AdaptConfig
    from ..adaptation.geometric import geometric_poses
    from ..models.device import resolve_device
    from ..training.predict import trajectory_from_relative

    cfg = AdaptConfig(camera_height=height, refine_steps=REFINE_STEPS if args.refine else 0)
    if args.runtime == "onnx" or str(args.checkpoint).endswith(".onnx"):
        raise ValueError("--camera-height and --refine read the frames with the PyTorch model; give a .ckpt and leave --runtime at torch")
    device = resolve_device(args.device)
    apply_shorthand_sources(args)
    rec = read_source(args)  # the road's homography and the epipolar error need the intrinsics: --fov or --intrinsics for a video or a folder
    res = geometric_poses(args.checkpoint, rec, cfg, device=device)
    log = res["log"]
    for note in (log["field_of_view"], log["exposure"]):
        if note:
            print(f"note: {note}", file=sys.stderr)
    poses = trajectory_from_relative(res["after"])
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    tmp.write_text("".join(pose_line(p, float(t), args.format) for p, t in zip(poses, rec.stamps)))
    tmp.replace(out)
    done = [f"rotations and directions refined on the flow ({log['refine_steps']} steps)"] if log["refine_steps"] else []
    if height is not None:
        done.append(f"lengths read off the road {height:g} m below on {log['pairs_with_road']} of {log['pairs']} pairs, "
                    f"the model's scaled by {log['median_gain']:.3f} (median)")
    print(f"wrote {len(poses)} poses to {out} ({args.format}); {' and '.join(done)}, in {log['wall_s']:.0f} s")
    return 0


def run(args) -> int:
    import itertools
    from pathlib import Path

    import numpy as np
    from tqdm import tqdm

    from ..geometry import pose_to_matrix
    from ..recordings.frames import FrameSpec
    from .sources import camera_height

    out = Path(args.out)
    if out.is_dir():
        raise IsADirectoryError(f"--out {out} is a folder; give the trajectory file to write")
    refuse_earlier([out], args.overwrite)
    height = camera_height(args.camera_height)
    if height is not None or args.refine:
        return geometric(args, out, height)
    model, norm, cfg, device = load_model(args)
    frames = frames_from(args, FrameSpec.of(cfg))
    first = next(frames, None)  # a source that cannot be read fails here, before anything is written
    if first is None:
        raise ValueError("no frames were read")
    model.reset()
    pose = np.eye(4)
    n = 0
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    try:
        with open(tmp, "w") as fh:
            for stamp, frame in tqdm(itertools.chain([first], frames), desc="infer", unit="frame", disable=args.no_progress):
                rel = model.step(norm(frame[None]).to(device))
                if rel is not None:
                    pose = pose @ pose_to_matrix(rel.cpu().double())[0].numpy()
                fh.write(pose_line(pose, stamp, args.format))
                n += 1
        tmp.replace(out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    print(f"wrote {n} poses to {out} ({args.format})")
    return 0
