"""``clvo synth``: render a synthetic KITTI-format data set with exact poses, depth and flow."""

import argparse
import sys

from .helpformat import HelpFormatter

HELP = "render a synthetic data set in the KITTI odometry layout (exact poses, optional depth and flow)"


def parse_sequences(values: list[str]) -> list[str]:
    """``00-10`` or ``00 03 07`` -> two-digit names."""
    out = []
    for v in values:
        for part in v.split(","):
            try:
                if "-" in part:
                    a, b = part.split("-", 1)
                    out += [f"{i:02d}" for i in range(int(a), int(b) + 1)]
                elif part:
                    out.append(f"{int(part):02d}")
            except ValueError:
                raise ValueError(f"--sequences: {part!r} is not a sequence number or a range like 00-10") from None
    return out


# generate.PRESETS's keys, named here so that parsing does not import the renderer (a test keeps them equal)
PRESET_NAMES = ["demo", "kitti-like", "walk", "flow", "flow-walk", "flow-street", "flow-corridor", "randomized"]


def steep_warning(name: str, seq: dict, motion: str) -> str | None:
    """A warning line for a replayed sequence whose road is steeper than roads are (its ground truth's
    height drifts), or None."""
    from ..synth.motion import MAX_ROAD_GRADE

    steep = seq.get("steepest_grade")
    if not steep or steep["grade"] <= MAX_ROAD_GRADE:
        return None
    first, last = steep["frames"]
    return (f"clvo synth: warning: sequence {name} ({motion}) climbs or falls {steep['grade']:.2f} m a metre around frames {first}-{last}: "
            f"no road is that steep (above {MAX_ROAD_GRADE}), so its heights drift there; the rendered road follows them, a ramp "
            "no car drives, and what a method scores on those frames measures the ground truth")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("synth", help=HELP, description=HELP, formatter_class=HelpFormatter)
    p.add_argument("--out", required=True, help="output root (KITTI layout: sequences/NN/..., poses/NN.txt)")
    p.add_argument("--preset", default="demo", choices=PRESET_NAMES,
                   help="demo: 8 x 250 frames at 128x384 (train 00-03, validate 04-05, test 06-07); "
                   "kitti-like: 11 sequences of KITTI's lengths at 192x640; walk: helmet camera, 30 Hz; "
                   "flow, flow-walk: flow pretraining pairs from random 6-DoF steps along streets or corridors; "
                   "flow-street, flow-corridor: flow pairs of plain driving or walking; "
                   "randomized: 12 x 250 street frames, each sequence with its own sun, sky, materials, camera "
                   "(focal length, pixel aspect, height, pitch) and sensor (exposure, contrast, white balance, grey, noise, blur)")
    p.add_argument("--sequences", nargs="+", help="sequence names, e.g. 00-10 or 00 01 02; each one's world, path and look are drawn "
                   "from --seed and its position in this list, not its name (--sequences 06 alone renders the first world; "
                   "give another --seed for another)")
    p.add_argument("--frames", type=int, help="frames per sequence (overrides the preset)")
    p.add_argument("--size", help="HEIGHTxWIDTH, multiples of 64 (e.g. 192x640)")
    p.add_argument("--round-size", action="store_true", help="round --size to multiples of 64")
    p.add_argument("--motion", help="car, car-bends (country roads and motorway ramps, bends at speed), walk, car-jitter, walk-jitter "
                   "(random 6-DoF steps for flow training) or replay:PATH (a KITTI pose file to follow)")
    p.add_argument("--stereo", action="store_true", help="also render the right camera (image_3), 0.54 m to the right")
    p.add_argument("--depth", action="store_true", help="write depth/NNNNNN.png (uint16, millimetres)")
    p.add_argument("--flow", action="store_true", help="write flow/NNNNNN.png: forward optical flow to the next frame")
    p.add_argument("--flow-format", default="png", choices=["png", "npy"], help="KITTI flow PNG or float32 .npy")
    p.add_argument("--no-photometric", action="store_true", help="no exposure/gamma drift and no sensor noise")
    p.add_argument("--vignetting", type=float, help="vignetting strength at the corners (0 = none; default: the preset's look)")
    p.add_argument("--look", choices=["plain", "randomized"],
                   help="plain, or a look, camera and sensor drawn per sequence (default: the preset's; randomized for --preset randomized)")
    p.add_argument("--grey", action="store_const", const=True, help="one grey channel, as KITTI's image_0 (default: the preset's look)")
    p.add_argument("--colour", dest="grey", action="store_const", const=False, help="colour in every sequence, also under --preset randomized")
    p.add_argument("--motion-blur", type=float, metavar="FRACTION",
                   help="shutter open for this fraction of the frame interval (0 = none; renders twice per frame)")
    p.add_argument("--fov", type=float, metavar="DEG", help="horizontal field of view of every sequence's camera "
                   "(default: the preset's look; KITTI's, 81.6 degrees across, under the plain look)")
    p.add_argument("--fov-range", type=float, nargs=2, metavar=("NARROWEST", "WIDEST"),
                   help="randomized look: its cameras span this many degrees across (default: 69.3-94.4, focal 0.8-1.25 x KITTI's)")
    p.add_argument("--textures", metavar="DIR", help="cut the surfaces' textures from the photos in DIR (.png, .jpg)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the worlds, paths and noise (the same seed renders the same bytes)")
    p.add_argument("--workers", type=int, default=1, help="processes rendering in parallel")
    p.add_argument("--overwrite", action="store_true", help="replace data already in --out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def run(args) -> int:
    from ..recordings.convert import parse_size
    from ..synth.generate import PRESETS, generate_dataset, preset_config

    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    if args.frames is not None and args.frames < 2:
        raise ValueError(f"--frames must be at least 2 (a sequence needs two frames for one relative pose), got {args.frames}")

    changes = {}
    if args.size:
        changes["height"], changes["width"] = parse_size(args.size, 64 if args.round_size else 0, "--size")
    frames = args.frames
    if args.motion:
        changes["motion"] = args.motion
        if args.motion.startswith("replay:") and not args.frames:
            frames = 0
    if args.look:
        changes["look"] = args.look
    changes.update(stereo=args.stereo, depth=args.depth, flow=args.flow or PRESETS[args.preset].flow, flow_format=args.flow_format,
                   photometric=not args.no_photometric, vignetting=args.vignetting, grey=args.grey, motion_blur=args.motion_blur,
                   textures=args.textures, fov=args.fov,
                   fov_range=tuple(args.fov_range) if args.fov_range else None, seed=args.seed)
    cfg = preset_config(args.preset, parse_sequences(args.sequences) if args.sequences else None, frames, **changes)
    manifest = generate_dataset(args.out, cfg, workers=args.workers, overwrite=args.overwrite, progress=not args.no_progress)
    for name, seq in manifest["sequences"].items():
        if warning := steep_warning(name, seq, cfg.motion):
            print(warning, file=sys.stderr)
    total = sum(s["frames"] for s in manifest["sequences"].values())
    print(f"wrote {len(manifest['sequences'])} sequences, {total} frames at {cfg.height}x{cfg.width} to {args.out}")
    return 0
