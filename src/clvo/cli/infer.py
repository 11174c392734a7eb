"""``clvo infer``: stream a folder of images or a video through a trained model."""

import argparse

HELP = "estimate the trajectory of an image folder or a video with a trained model"


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("infer", help=HELP, description=HELP + " (streaming: constant memory, any length)")
    p.add_argument("--checkpoint", required=True)
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--images", help="folder of .png/.jpg frames, in name order")
    src.add_argument("--video", help="a video file OpenCV can read")
    p.add_argument("--out", required=True, help="trajectory file to write")
    p.add_argument("--format", default="kitti", choices=["kitti", "tum"])
    p.add_argument("--fps", type=float, default=10.0, help="frame rate for TUM time stamps of an image folder")
    return p


def frames_from(args, H: int, W: int):
    """Yields (time stamp, (H, W, 3) uint8 RGB) one frame at a time."""
    from pathlib import Path

    import cv2

    from ..data.cache import load_frame
    from ..data.kitti import image_files

    if args.images:
        for i, f in enumerate(image_files(Path(args.images))):
            yield i / args.fps, load_frame(f, H, W)
        return
    cap = cv2.VideoCapture(args.video)
    if not cap.isOpened():
        from ..io import FormatError

        raise FormatError(args.video, None, "cannot be opened as a video")
    fps = cap.get(cv2.CAP_PROP_FPS) or args.fps
    i = 0
    while True:
        ok, img = cap.read()
        if not ok:
            break
        yield i / fps, cv2.resize(img, (W, H), interpolation=cv2.INTER_AREA)[..., ::-1]
        i += 1


def run(args) -> int:
    from pathlib import Path

    import numpy as np
    from tqdm import tqdm

    from ..geometry import pose_to_matrix
    from ..geometry.np_se3 import matrix_to_quat_xyzw
    from ..training.checkpoint import load_trained

    model, norm, cfg = load_trained(args.checkpoint)
    H, W = cfg["model"]["height"], cfg["model"]["width"]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    model.reset()
    pose = np.eye(4)
    n = 0
    with open(out, "w") as fh:
        for stamp, frame in tqdm(frames_from(args, H, W), desc="infer", unit="frame"):
            rel = model.step(norm(frame[None]))
            if rel is not None:
                pose = pose @ pose_to_matrix(rel.double())[0].numpy()
            if args.format == "kitti":
                fh.write(" ".join(f"{v:.9e}" for v in pose[:3].ravel()) + "\n")
            else:
                q = matrix_to_quat_xyzw(pose[None, :3, :3])[0]
                fh.write(f"{stamp:.6f} " + " ".join(f"{v:.9e}" for v in (*pose[:3, 3], *q)) + "\n")
            n += 1
    if n == 0:
        raise ValueError("no frames were read")
    print(f"wrote {n} poses to {out} ({args.format})")
    return 0
