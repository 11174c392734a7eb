"""``clvo convert``: KITTI, TUM RGB-D, EuRoC, Malaga, mocap, image folders and videos into the
KITTI layout that every other command reads."""

import argparse

from .helpformat import HelpFormatter
from .sources import add_source_options, read_source

HELP = "convert a recording (kitti, tum, euroc, malaga, mocap, folder, video) into a KITTI-layout sequence"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("convert", help=HELP, description=HELP, formatter_class=HelpFormatter)
    add_source_options(p, required=True)
    p.add_argument("--to", default="kitti", choices=["kitti"], help="layout to write")
    p.add_argument("--out", required=True, help="KITTI root to write into (sequences/NN/..., poses/NN.txt)")
    p.add_argument("--sequence", default="00", help="name of the written sequence")
    p.add_argument("--size", help="resample the written images to HEIGHTxWIDTH (intrinsics follow)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing sequence of that name")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def run(args) -> int:
    from ..recordings.convert import parse_size, write_kitti_sequence

    size = parse_size(args.size, option="--size") if args.size else None
    rec = read_source(args)
    info = write_kitti_sequence(rec, args.out, args.sequence, size, progress=not args.no_progress, overwrite=args.overwrite)
    for note in info["notes"]:
        print(note)
    extras = [x for x, on in (("poses", info["poses"]), ("gps", info["gps"]), ("stereo", info["stereo"])) if on]
    h, w = info["size"]
    print(f"wrote {info['frames']} frames ({info['camera']}, {w}x{h}{', ' + ', '.join(extras) if extras else ''}) "
          f"to {args.out}/sequences/{args.sequence}" + (f"; {info['dropped']} dropped" if info["dropped"] else ""))
    return 0
