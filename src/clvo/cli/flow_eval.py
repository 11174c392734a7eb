"""``clvo flow-eval``: EPE and Fl-all of a FlowNet2 checkpoint per stage, beside zero flow,
OpenCV DIS and Farneback on the same rendered pairs; flow_metrics.json and colour-wheel images."""

import argparse

from .helpformat import HelpFormatter
from .outputs import add_overwrite, refuse_earlier

HELP = "evaluate a FlowNet2 checkpoint's optical flow per stage against zero flow, OpenCV DIS and Farneback"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("flow-eval", help=HELP, description=HELP + ". Pairs come from clvo synth --flow data (KITTI flow PNGs).",
                       formatter_class=HelpFormatter)
    p.add_argument("--checkpoint", help="FlowNet2-C/-S/-CS/-CSS .pth.tar (NVIDIA's layout); without it only the classical rows")
    p.add_argument("--data", required=True, help="KITTI-layout root with sequences/NN/flow/")
    p.add_argument("--sequences", nargs="+", required=True, metavar="NN", help="sequences of --data whose flow pairs to evaluate")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for flow_metrics.json and the colour-wheel images")
    p.add_argument("--size", help="HEIGHTxWIDTH to evaluate at, an integer division of the rendered size (default: the checkpoint's training size)")
    p.add_argument("--max-pairs", type=int, default=0, help="at most this many pairs (0 = all)")
    p.add_argument("--device", default="auto", help="torch device of the network: auto (CUDA where present), cpu, cuda, cuda:N, mps")
    p.add_argument("--images", type=int, default=4, help="colour-wheel images of this many pairs")
    add_overwrite(p, "flow_metrics.json and images")
    p.add_argument("--unlabeled", action="store_true",
                   help="real frames without flow ground truth: score consecutive frames of the sequences' images by photometric and "
                   "census error after warping and by forward-backward consistency (--size needed without a checkpoint)")
    p.add_argument("--camera-height", type=float, metavar="M",
                   help="with --unlabeled: also score the flow on the lane ahead against the flow the ground-truth motion gives a flat "
                   "road M metres below the camera (KITTI's: 1.65), its pitch from the motion; needs poses/NN.txt and calib.txt")
    return p


def format_unlabeled_table(results: dict, seconds: dict) -> str:
    road = any("road_epe" in m for m in results.values())
    head = ["method", "photometric error", "census error", "forward-backward consistent"]
    head += ["road EPE (px)", "road flow ratio"] if road else []
    lines = ["| " + " | ".join(head + ["ms / pair"]) + " |", "|" + "---|" * (len(head) + 1)]
    for name, m in results.items():
        ms = f"{1000 * seconds[name]:.1f}" if name in seconds else "-"
        fb = f"{100 * m['fb_consistent']:.1f} %" if m["fb_consistent"] is not None else "-"
        cells = [name, f"{m['photometric']:.4f}", f"{m['census']:.4f}", fb]
        cells += [f"{m['road_epe']:.3f}", f"{m['road_ratio']:.3f}"] if road else []
        lines.append("| " + " | ".join(cells + [ms]) + " |")
    return "\n".join(lines)


def unlabeled_pairs(found: list, height: int, width: int, max_pairs: int):
    """(N, 2, H, W, 3) uint8 RGB consecutive-frame pairs of each found sequence's images at the size."""
    import numpy as np

    from ..recordings.frames import FrameSpec, load_frame

    pairs = []
    for files in found:
        frames = [load_frame(f, FrameSpec(height, width)) for f in files.images]
        pairs += [np.stack([a, b]) for a, b in zip(frames[:-1], frames[1:])]
    return np.stack(pairs[:max_pairs] if max_pairs else pairs)


def road_targets(found: list, height: int, width: int, max_pairs: int, camera_height: float):
    """The road's flow under each pair's ground-truth motion and the lane ahead, (N, H, W, 2) and
    (N, H, W), in :func:`unlabeled_pairs`' order (its frames resized whole, the intrinsics following)."""
    import numpy as np

    from ..evaluation.road_flow import road_pairs
    from ..io import FormatError
    from ..recordings.frames import FrameSpec
    from ..recordings.readers.kitti import sequence_camera

    flows, masks = [], []
    for files in found:
        cam = sequence_camera(files)
        if cam is None:
            raise FormatError(files.images[0].parent.parent / "calib.txt", None, "is missing or has no line for this camera: "
                              "--camera-height needs the intrinsics")
        f, m = road_pairs(FrameSpec(height, width).camera(cam).K, files.poses, list(range(len(files.images) - 1)), (height, width),
                          camera_height)
        flows.append(f)
        masks.append(m)
    flows, masks = np.concatenate(flows), np.concatenate(masks)
    return (flows[:max_pairs], masks[:max_pairs]) if max_pairs else (flows, masks)


def run_unlabeled(args, model, size, seqs) -> int:
    import json
    from pathlib import Path

    from ..recordings.readers.kitti import find_sequence
    from ..training.flow_eval import evaluate_unlabeled

    if size is None:
        raise ValueError("--unlabeled needs --size HEIGHTxWIDTH (or a --checkpoint, whose training size is used)")
    if args.camera_height is not None and not args.camera_height > 0:
        raise ValueError(f"--camera-height is the camera's height over the road in metres (> 0), got {args.camera_height}")
    found = [find_sequence(args.data, name, "auto", need_poses=args.camera_height is not None) for name in seqs]
    if all(len(f.images) < 2 for f in found):
        raise ValueError(f"{args.data}: no consecutive frames in sequences {seqs}")
    images = unlabeled_pairs(found, int(size[0]), int(size[1]), args.max_pairs)
    road = None if args.camera_height is None else road_targets(found, int(size[0]), int(size[1]), args.max_pairs, args.camera_height)
    if road is not None and not road[1].any():
        print("note: no pair moves 0.1 m or more (or no step gives the camera's pitch): the road columns are empty")
    results, seconds = evaluate_unlabeled(model, images, road)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = format_unlabeled_table(results, seconds)
    meta = {"checkpoint": args.checkpoint, "data": args.data, "sequences": seqs, "size": [int(size[0]), int(size[1])], "pairs": len(images),
            "labels": "none: photometric error is mean |I1 - I2 warped| of grey in [0, 1]; census error the share of differing 7x7 census bits"}
    if road is not None:
        meta.update(camera_height_m=args.camera_height, road="the lane ahead (5-20 m, 1.5 m either side) against the flow the "
                    "ground-truth motion gives a flat road; road flow ratio: the median along-flow ratio (1 = right, zero flow 0)")
    (out / "flow_metrics.json").write_text(json.dumps(dict(meta, methods=results, seconds_per_pair=seconds), indent=2) + "\n")
    (out / "flow_metrics.md").write_text(table + "\n")
    print(f"{len(images)} pairs of real frames at {size[0]}x{size[1]} (no flow labels)")
    print(table)
    print(f"written to {out}: flow_metrics.json, flow_metrics.md")
    return 0


def format_flow_table(results: dict, seconds: dict) -> str:
    lines = ["| method | EPE (px) | Fl-all (%) | ms / pair |", "|---|---|---|---|"]
    for name, m in results.items():
        ms = f"{1000 * seconds[name]:.1f}" if name in seconds else "-"
        lines.append(f"| {name} | {m['epe']:.3f} | {m['fl_all_pct']:.2f} | {ms} |")
    return "\n".join(lines)


def run(args) -> int:
    import json
    from pathlib import Path

    import cv2
    import numpy as np

    from ..evaluation.flow import flow_to_color
    from ..models.checkpoints import flownet2_meta, load_flownet2
    from ..models.device import resolve_device
    from ..recordings.convert import parse_size
    from ..training.flow_eval import evaluate_flow
    from ..training.flow_pairs import load_flow_pairs
    from .synth import parse_sequences


    refuse_earlier([Path(args.out) / "flow_metrics.json"], args.overwrite)
    model, size = None, None
    if args.checkpoint:
        model = load_flownet2(args.checkpoint).to(resolve_device(args.device))
        size = flownet2_meta(args.checkpoint).get("input_size")
    if args.size:
        size = parse_size(args.size, option="--size")
    seqs = parse_sequences(args.sequences)
    if args.camera_height is not None and not args.unlabeled:
        raise ValueError("--camera-height scores flow on frames without flow labels: give it with --unlabeled")
    if args.unlabeled:
        return run_unlabeled(args, model, size, seqs)
    if size is None:
        first = next((Path(args.data) / "sequences" / seqs[0] / "flow").glob("*.png"), None)
        if first is None:
            raise FileNotFoundError(f"{Path(args.data) / 'sequences' / seqs[0] / 'flow'}: no flow PNGs (real frames: --unlabeled)")
        size = cv2.imread(str(first), cv2.IMREAD_UNCHANGED).shape[:2]
    pairs = load_flow_pairs(args.data, seqs, int(size[0]), int(size[1]), None, True, args.max_pairs)
    results, seconds, flows = evaluate_flow(model, pairs)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = format_flow_table(results, seconds)
    meta = {"checkpoint": args.checkpoint, "data": args.data, "sequences": seqs, "size": [int(size[0]), int(size[1])], "pairs": len(pairs),
            "mean_true_flow_px": float(np.linalg.norm(pairs.flow, axis=-1)[np.asarray(pairs.valid)].mean()),
            "valid_share": float(np.asarray(pairs.valid).mean())}
    (out / "flow_metrics.json").write_text(json.dumps(dict(meta, methods=results, seconds_per_pair=seconds), indent=2) + "\n")
    (out / "flow_metrics.md").write_text(table + "\n")
    ours = [n for n in results if n.startswith("FlowNet2")]
    shown = [("ground truth", np.asarray(pairs.flow))] + ([(ours[-1], flows[ours[-1]])] if ours else []) + [("DIS (medium)", flows["DIS (medium)"])]
    for k in np.linspace(0, len(pairs) - 1, min(args.images, len(pairs))).round().astype(int):
        top = float(np.linalg.norm(pairs.flow[k], axis=-1).max())
        tiles = [np.asarray(pairs.images[k, 0])] + [flow_to_color(f[k], top) for _, f in shown]
        gt_valid = np.asarray(pairs.valid[k])[..., None]
        tiles[1] = np.where(gt_valid, tiles[1], 0).astype(np.uint8)
        strip = np.concatenate(tiles, 0)
        name, frame = pairs.index[k]
        cv2.imwrite(str(out / f"flow_{name}_{frame:06d}.png"), strip[..., ::-1])
    print(f"{len(pairs)} pairs at {size[0]}x{size[1]}, mean true flow {meta['mean_true_flow_px']:.2f} px")
    print(table)
    print(f"written to {out}: flow_metrics.json, flow_metrics.md, flow_*.png (image | {' | '.join(n for n, _ in shown)})")
    return 0
