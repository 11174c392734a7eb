"""The options that name a recording of any layout (``--from FORMAT SRC`` and the camera, time and
mocap details), shared by ``clvo convert``, ``clvo infer`` and ``clvo baseline``."""


def add_source_options(p, required: bool) -> None:
    """``--from FORMAT SRC`` (required, or optional where a command has other ways to name its input)."""
    from ..recordings.readers import READERS

    p.add_argument("--from", dest="recording", nargs=2, metavar=("FORMAT", "SRC"), required=required,
                   help=f"the recording to read: FORMAT one of {', '.join(READERS)}; SRC for kitti: ROOT/sequences/NN; tum: the rgbd_dataset_* "
                   "folder; euroc: the folder holding mav0; malaga: malaga-urban-dataset-extract-NN; mocap, folder: an image folder (or a "
                   "video for mocap); video: the file")
    p.add_argument("--every", type=int, default=1, help="keep every K-th frame (the paper takes every 6th of its 30 Hz walking data)")
    p.add_argument("--crop", help="centred crop HEIGHTxWIDTH; 'kitti' for KITTI's aspect (Malaga's default), 'none'")
    p.add_argument("--camera", help="kitti: image_0 or image_2 (default: image_2 for learned models, image_0 for baselines, where present); "
                   "euroc: cam0 or cam1; tum: fr1, fr2 or fr3 (default: from the folder name)")
    p.add_argument("--intrinsics", nargs=4, type=float, metavar=("FX", "FY", "CX", "CY"), help="folder, video, mocap: pinhole intrinsics")
    p.add_argument("--fov", type=float, help="folder, video, mocap: horizontal field of view in degrees, when the intrinsics are unknown")
    p.add_argument("--distortion", nargs="+", type=float, metavar="K", help="folder, video, mocap: OpenCV distortion k1 k2 p1 p2 [k3]; images are undistorted")
    p.add_argument("--times", help="folder, mocap: a file of frame time stamps in seconds, one a line")
    p.add_argument("--fps", type=float, help="folder, video, mocap: frame rate, when neither --times nor numeric file names give the times")
    p.add_argument("--mocap", help="mocap: the motion-capture CSV (time, position, quaternion)")
    p.add_argument("--columns", default="", help="mocap: column names, e.g. time=t,qw=rw,time_scale=1e-9 (defaults time,x,y,z,qx,qy,qz,qw)")
    p.add_argument("--body-to-camera", help="mocap: file with the 4x4 (or 3x4) camera-to-body transform T_BC of the rig")
    p.add_argument("--max-gap", type=float, default=0.05, help="longest ground-truth gap (s) a frame time may be interpolated across")


def add_shorthand_sources(p) -> None:
    """``--images DIR`` and ``--video FILE``, short for ``--from folder DIR`` and ``--from video FILE``."""
    src = p.add_mutually_exclusive_group()
    src.add_argument("--images", help="folder of .png/.jpg frames, in name order (as --from folder)")
    src.add_argument("--video", help="a video file OpenCV can read (as --from video)")


def apply_shorthand_sources(args) -> None:
    """``--images``/``--video`` as the ``--from`` they stand for (an image folder without time
    stamps at 10 Hz)."""
    if args.images or args.video:
        args.recording = ["folder", args.images] if args.images else ["video", args.video]
        if args.images and args.fps is None and args.times is None:
            args.fps = 10.0


def read_matrix(path) -> "object":
    import numpy as np

    from ..io import FormatError
    from ..io._table import parse_table

    values, _ = parse_table(path, (), min_columns=1)
    m = values.ravel()
    if m.size not in (12, 16):
        raise FormatError(path, None, f"holds {m.size} numbers; a transform is 12 (3x4) or 16 (4x4)")
    T = np.eye(4)
    T[: m.size // 4] = m.reshape(-1, 4)
    return T


def read_source(args, fov_default: float | None = None):
    """The Recording ``--from``/``SRC`` name, cropped and subsampled as ``--crop`` and ``--every`` say;
    ``fov_default`` stands in for unknown intrinsics where the caller does not use them (a learned
    model reads pixels only)."""
    from ..recordings.convert import parse_size
    from ..recordings.readers.malaga import kitti_crop

    if args.every < 1:
        raise ValueError(f"--every must be a positive whole number, got {args.every}")
    from ..recordings.readers import READERS

    if not getattr(args, "recording", None):
        raise ValueError("name the recording: --from FORMAT SRC")
    args.source, args.src = args.recording
    if args.source not in READERS:
        raise ValueError(f"--from {args.source}: the formats are {', '.join(READERS)}")
    rec = _read(args, fov_default)
    if args.crop == "none":
        rec.crop = None
    elif args.crop == "kitti":
        rec.crop = kitti_crop(rec.camera.size)
    elif args.crop:
        ch, cw = parse_size(args.crop, option="--crop")
        h, w = rec.camera.size
        rec.crop = ((h - ch) // 2, (w - cw) // 2, (ch, cw))
    return rec.every(args.every) if args.every > 1 else rec


def _read(args, fov_default):
    from pathlib import Path

    import numpy as np

    from ..io import FormatError
    from ..recordings import readers

    src = Path(args.src)
    if not src.exists():
        raise FormatError(src, None, "no such file or folder")
    K = None
    if args.intrinsics:
        fx, fy, cx, cy = args.intrinsics
        K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
    optics = dict(K=K, fov=args.fov if args.fov or K is not None else fov_default, distortion=args.distortion)
    if args.source == "kitti":
        return readers.read_kitti(src.parent.parent, src.name, args.camera or "auto")
    if args.source == "tum":
        return readers.read_tum_rgbd(src, args.camera, args.max_gap, need_poses=False)
    if args.source == "euroc":
        return readers.read_euroc(src, args.camera or "cam0", args.max_gap, need_poses=False)
    if args.source == "malaga":
        return readers.read_malaga(src, crop_to_kitti=args.crop in (None, "kitti"))
    if args.source == "video":
        return readers.read_video(src, fps=args.fps, **optics)
    frames = readers.read_video(src, fps=args.fps, **optics) if src.is_file() else readers.read_image_folder(src, times=args.times, fps=args.fps, **optics)
    if args.source == "folder":
        return frames
    if not args.mocap:
        raise ValueError("--from mocap needs --mocap CSV (the motion-capture poses)")
    T_BC = read_matrix(args.body_to_camera) if args.body_to_camera else None
    return readers.read_mocap(frames, args.mocap, T_BC, readers.MocapColumns.parse(args.columns), args.max_gap)


def camera_height(text: str) -> float | None:
    """``--camera-height``: metres above the road, or ``none`` (handheld: no road, no metric scale)."""
    if text.lower() == "none":
        return None
    try:
        h = float(text)
    except ValueError:
        raise ValueError(f"--camera-height must be metres above the road or 'none', got {text!r}") from None
    if not h > 0:
        raise ValueError(f"--camera-height must be positive (metres above the road), got {text}")
    return h
