"""Write synthetic sequences in the KITTI odometry layout, streaming one frame at a time.

``<out>/sequences/NN/image_2/000000.png`` (and ``image_3`` for stereo), ``calib.txt`` (P0-P3),
``times.txt``, optional ``depth/000000.png`` (uint16, millimetres, 0 = no value) and
``flow/000000.png`` (forward flow to the next frame in KITTI's flow PNG encoding, or ``.npy``),
``<out>/poses/NN.txt`` and ``<out>/manifest.json``. The same seed gives the same bytes.
"""

import json
import shutil
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..io import read_kitti_poses, write_kitti_poses, write_kitti_times
from ..recordings.interpolate import interpolate_poses
from ..recordings.recording import IMAGE_SUFFIXES, degrees_across
from .camera import KITTI_K, KITTI_SIZE, Camera, kitti_camera
from .look import PLAIN, Look, draw_look, spread_focal, with_overrides
from .motion import CameraPath, car_path, jitter_path, replay_path, steepest_grade, walk_path
from .photometric import Photometric, vignette
from .render import NEAR, Renderer
from .world import BLOB, build_world

KITTI_LENGTHS = [4541, 1101, 4661, 801, 271, 2761, 1101, 1101, 4071, 1591, 1201]


@dataclass
class SynthConfig:
    """What to render. ``frames`` is one count for every sequence or one per sequence."""

    sequences: list[str] = field(default_factory=lambda: ["00", "01", "02", "03", "04", "05", "06", "07"])
    frames: list[int] | int = 250
    height: int = 128
    width: int = 384
    motion: str = "car"  # car | car-bends | walk | car-jitter | walk-jitter | replay:PATH
    stereo: bool = False
    depth: bool = False
    flow: bool = False
    flow_format: str = "png"  # png (KITTI flow encoding) | npy
    photometric: bool = True
    look: str = "plain"  # plain | randomized (one look drawn per sequence; see look.py)
    vignetting: float | None = None  # None: the look's own (plain: none)
    grey: bool | None = None  # None: the look's own (plain: colour; randomized: half the sequences grey)
    motion_blur: float | None = None  # shutter fraction; None: the look's own (plain: none)
    textures: str | None = None  # a folder of photos to cut the surfaces' textures from
    fov: float | None = None  # horizontal field of view in degrees; None: the look's own focal length
    fov_range: tuple[float, float] | None = None  # randomized look: the cameras' span in degrees across, instead of 69.3-94.4
    seed: int = 0

    def frame_counts(self) -> list[int]:
        if isinstance(self.frames, int):
            return [self.frames] * len(self.sequences)
        if len(self.frames) != len(self.sequences):
            raise ValueError(f"{len(self.frames)} frame counts for {len(self.sequences)} sequences")
        return list(self.frames)


PRESETS = {
    "demo": SynthConfig(),
    "kitti-like": SynthConfig(sequences=[f"{i:02d}" for i in range(11)], frames=KITTI_LENGTHS, height=192, width=640),
    "walk": SynthConfig(sequences=["00", "01", "02", "03"], frames=600, height=192, width=256, motion="walk"),
    # Flow pretraining pairs (clvo pretrain-flow): random 6-DoF steps along streets and corridors.
    "flow": SynthConfig(sequences=[f"{i:02d}" for i in range(8)], frames=400, motion="car-jitter", flow=True),
    "flow-walk": SynthConfig(sequences=[f"{i:02d}" for i in range(4)], frames=400, motion="walk-jitter", flow=True),
    # ... and plain driving and walking, whose small flow is what CL-VO's cascade sees in use.
    "flow-street": SynthConfig(sequences=[f"{i:02d}" for i in range(8)], frames=400, motion="car", flow=True),
    "flow-corridor": SynthConfig(sequences=[f"{i:02d}" for i in range(4)], frames=400, motion="walk", flow=True),
    # Streets whose look, camera and sensor are drawn per sequence, wide enough to cover real cameras.
    "randomized": SynthConfig(sequences=[f"{i:02d}" for i in range(12)], look="randomized"),
}


def preset_config(preset: str, sequences: list[str] | None = None, frames: int | None = None, **changes) -> SynthConfig:
    """A preset with its sequences, frame counts and other fields changed. Named sequences of a
    preset with per-sequence lengths (kitti-like) keep their own lengths unless ``frames`` is given."""
    if preset not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESETS)}, got {preset!r}")
    cfg = PRESETS[preset]
    if sequences:
        changes["sequences"] = list(sequences)
        if isinstance(cfg.frames, list) and frames is None:
            lengths = dict(zip(cfg.sequences, cfg.frames))
            changes["frames"] = [lengths.get(s, cfg.frames[0]) for s in sequences]
    if frames is not None:
        changes["frames"] = frames  # 0: a replayed path's whole length
    return replace(cfg, **changes)


def sequence_seed(seed: int, index: int) -> int:
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def sequence_look(config: SynthConfig, index: int) -> Look:
    """The look of sequence ``index``: plain, or drawn from the sequence's seed; the config's
    vignetting, grey, motion blur and field of view, where given, override it."""
    look = PLAIN
    if config.look == "randomized":
        look = draw_look(np.random.default_rng([sequence_seed(config.seed, index), 3]))
        if config.fov_range is not None:
            look = spread_focal(look, (fov_focal_scale(config.fov_range[1]), fov_focal_scale(config.fov_range[0])))
    elif config.look != "plain":
        raise ValueError(f"look must be plain or randomized, got {config.look!r}")
    focal_scale = None if config.fov is None else fov_focal_scale(config.fov)
    return with_overrides(look, vignetting=config.vignetting, grey=config.grey, motion_blur=config.motion_blur, focal_scale=focal_scale)


def fov_focal_scale(fov_deg: float) -> float:
    """The ``Look.focal_scale`` of a camera ``fov_deg`` degrees across (KITTI's: 81.6)."""
    return KITTI_SIZE[1] / (2 * KITTI_K[0, 0] * np.tan(np.radians(fov_deg) / 2))


def focal_scale_fov(focal_scale: float) -> float:
    """Degrees across of a camera of ``Look.focal_scale`` (the inverse of :func:`fov_focal_scale`)."""
    return degrees_across(KITTI_SIZE[1], KITTI_K[0, 0] * focal_scale)


def make_path(config: SynthConfig, index: int, n_frames: int, look: Look = PLAIN) -> CameraPath:
    """The camera path of sequence ``index``, the camera ``look.height_m`` above the road where
    given (car and replayed paths)."""
    seed = sequence_seed(config.seed, index)
    height = {} if look.height_m is None else {"camera_height": look.height_m}
    if config.motion in ("car", "car-bends"):
        speed = {} if look.max_speed_ms is None else {"max_speed": look.max_speed_ms}
        return car_path(n_frames, seed=seed, bends=config.motion == "car-bends", **height, **speed)
    if config.motion == "walk":
        return walk_path(n_frames, seed=seed)
    if config.motion in ("car-jitter", "walk-jitter"):
        return jitter_path(n_frames, seed=seed, base=config.motion.split("-")[0])
    if config.motion.startswith("replay:"):
        poses = read_replay_poses(config.motion.split(":", 1)[1])
        return replay_path(poses[:n_frames] if n_frames else poses, **height)
    raise ValueError(f"motion must be car, car-bends, walk, car-jitter, walk-jitter or replay:PATH, got {config.motion!r}")


def mount(pitch_deg: float) -> np.ndarray:
    """Camera-to-vehicle rotation (4x4) of a camera pitched ``pitch_deg`` down."""
    p = np.radians(pitch_deg)
    M = np.eye(4)
    M[1:3, 1:3] = [[np.cos(p), np.sin(p)], [-np.sin(p), np.cos(p)]]
    return M


def occluder_at(path: CameraPath, k: int):
    """The hand: a sphere low and right in front of the camera while ``path.occluder[k]``."""
    if path.occluder is None or not path.occluder[k]:
        return None
    wobble = 0.04 * np.sin(0.7 * k)
    return (np.array([0.16 + wobble, 0.30, 0.55]), 0.13)


def flow_to_next(camera: Camera, hits, T_next: np.ndarray, next_depth: np.ndarray | None = None, rel_tol: float = 0.03):
    """Forward optical flow (H, W, 2) from this frame's hit points seen from the next pose, and
    its validity, as KITTI's flow PNG marks it: a static surface in front of the next camera,
    inside its view, and (given the next frame's z-depth ``next_depth``) not hidden there behind
    something nearer than ``rel_tol`` of its depth at all four neighbours of where it lands."""
    R, o = T_next[:3, :3], T_next[:3, 3]
    hit = np.isfinite(hits.depth).reshape(-1, 1)
    pc = (np.where(hit, hits.points.reshape(-1, 3), o).astype(np.float64) - o) @ R
    z = pc[:, 2].reshape(hits.depth.shape)
    K = camera.K
    with np.errstate(divide="ignore", invalid="ignore"):
        u2 = (K[0, 0] * pc[:, 0] / pc[:, 2] + K[0, 2]).reshape(z.shape)
        v2 = (K[1, 1] * pc[:, 1] / pc[:, 2] + K[1, 2]).reshape(z.shape)
    v, u = np.mgrid[0 : camera.height, 0 : camera.width]
    flow = np.stack([u2 - u, v2 - v], -1).astype(np.float32)
    valid = np.isfinite(hits.depth) & (z > NEAR) & (hits.material != BLOB)
    with np.errstate(invalid="ignore"):
        valid &= (u2 >= 0) & (u2 <= camera.width - 1) & (v2 >= 0) & (v2 <= camera.height - 1)
    if next_depth is not None:
        x0 = np.clip(np.floor(np.where(valid, u2, 0)).astype(int), 0, camera.width - 2)
        y0 = np.clip(np.floor(np.where(valid, v2, 0)).astype(int), 0, camera.height - 2)
        far = np.maximum.reduce([next_depth[y0 + dy, x0 + dx] for dy in (0, 1) for dx in (0, 1)])
        valid &= z <= far * (1 + rel_tol)
    flow[~valid] = 0
    return flow, valid


def encode_kitti_flow(flow: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """KITTI flow PNG, as a BGR array for cv2: R = u*64 + 2^15, G = v*64 + 2^15, B = valid."""
    enc = np.clip(flow * 64.0 + 2**15, 0, 2**16 - 1).astype(np.uint16)
    return np.dstack([valid.astype(np.uint16), enc[..., 1], enc[..., 0]])


def encode_depth_mm(depth: np.ndarray) -> np.ndarray:
    mm = np.where(np.isfinite(depth), np.round(depth * 1000.0), 0)
    return np.where(mm <= 65535, mm, 0).astype(np.uint16)


class SequenceRenderer:
    """Everything needed to render frames of one sequence, in any order and in any process."""

    def __init__(self, config: SynthConfig, index: int, n_frames: int, root: Path):
        self.config, self.root = config, root
        self.name = config.sequences[index]
        self.look = look = sequence_look(config, index)
        self.path = make_path(config, index, n_frames, look)
        seed = sequence_seed(config.seed, index)
        textures = texture_files(config.textures) if config.textures else None
        self.world = build_world(self.path, seed=seed + 1, look=look, textures=textures)
        if look.pitch_deg:
            self.path.poses = self.path.poses @ mount(look.pitch_deg)  # rendered poses; the written ones start at identity
        self.camera = kitti_camera(config.height, config.width, look.focal_scale, look.aspect)
        self.renderer = Renderer(self.world, self.camera)
        n = len(self.path)
        self.photo = Photometric.drift(n, seed + 2, look=look) if config.photometric else Photometric.none(n, grey=look.grey)
        self.vignette = vignette(config.height, config.width, look.vignetting) if look.vignetting > 0 else None
        self.right = np.eye(4)
        self.right[0, 3] = self.camera.baseline
        self.dir = root / "sequences" / self.name

    def render_frame(self, k: int) -> None:
        import cv2

        cfg, T = self.config, self.path.poses[k]
        rgb, hits = self.renderer.render(T, occluder_at(self.path, k))
        name = f"{k:06d}"
        cv2.imwrite(str(self.dir / "image_2" / f"{name}.png"), self._encode(self._blurred(rgb, k, np.eye(4)), k))
        if cfg.stereo:
            rgb_r, _ = self.renderer.render(T @ self.right)
            cv2.imwrite(str(self.dir / "image_3" / f"{name}.png"), self._encode(self._blurred(rgb_r, k, self.right), k))
        if cfg.depth:
            cv2.imwrite(str(self.dir / "depth" / f"{name}.png"), encode_depth_mm(hits.depth))
        if cfg.flow and k + 1 < len(self.path):
            T_next = self.path.poses[k + 1]
            next_depth = self.renderer.cast(T_next, occluder_at(self.path, k + 1)).depth
            flow, valid = flow_to_next(self.camera, hits, T_next, next_depth)
            if cfg.flow_format == "npy":
                np.save(self.dir / "flow" / f"{name}.npy", np.where(valid[..., None], flow, np.nan).astype(np.float32))
            else:
                cv2.imwrite(str(self.dir / "flow" / f"{name}.png"), encode_kitti_flow(flow, valid))

    def _blurred(self, rgb: np.ndarray, k: int, offset: np.ndarray) -> np.ndarray:
        """Motion blur: the mean of the frame and of the camera ``look.motion_blur`` of the way to
        the next frame (``offset``: the right camera's place on the rig)."""
        if not self.look.motion_blur or k + 1 >= len(self.path):
            return rgb
        T = interpolate_poses(np.array([0.0, 1.0]), self.path.poses[k : k + 2], np.array([self.look.motion_blur]))[0][0] @ offset
        late, _ = self.renderer.render(T, occluder_at(self.path, k))
        return 0.5 * (rgb + late)

    def _encode(self, rgb: np.ndarray, k: int) -> np.ndarray:
        """8-bit BGR (or grey) as cv2 writes it."""
        out = self.photo.apply(rgb, k, self.vignette)
        return out if out.ndim == 2 else out[..., ::-1]

    def write_metadata(self) -> None:
        c = self.config
        for sub in ["image_2"] + ["image_3"] * c.stereo + ["depth"] * c.depth + ["flow"] * c.flow:
            (self.dir / sub).mkdir(parents=True, exist_ok=True)
        calib = self.camera.projection_matrices()
        (self.dir / "calib.txt").write_text("".join(f"{k}: " + " ".join(f"{v:.12e}" for v in P.ravel()) + "\n" for k, P in calib.items()))
        write_kitti_times(self.dir / "times.txt", self.path.stamps)
        write_kitti_poses(self.root / "poses" / f"{self.name}.txt", self.poses())

    def poses(self) -> np.ndarray:
        """The ground truth as written: the rendered poses in the first camera's frame."""
        P = self.path.poses
        if not self.look.pitch_deg:
            return P
        out = np.linalg.inv(P[0]) @ P
        out[0] = np.eye(4)
        return out


_SEQUENCES: dict = {}


def _render_chunk(task) -> int:
    """Render frames [start, stop) of a sequence. Forked workers find the sequences the parent
    built; any other process builds its own once."""
    config, index, n_frames, root, start, stop = task
    key = (root, index)
    if key not in _SEQUENCES:
        _SEQUENCES[key] = SequenceRenderer(config, index, n_frames, Path(root))
    seq = _SEQUENCES[key]
    for k in range(start, stop):
        seq.render_frame(k)
    return stop - start


def check_config(config: SynthConfig) -> None:
    """Everything that would fail half-way through rendering, said before anything is written."""
    check_size(config.height, config.width)
    replay = config.motion.startswith("replay:")
    counts = config.frame_counts()
    bad = [n for n in counts if n < 2 and not (replay and n == 0)]
    if bad:
        raise ValueError(f"--frames must be at least 2 (a sequence needs two frames for one relative pose), got {bad[0]}")
    if config.vignetting is not None and not 0.0 <= config.vignetting <= 1.0:
        raise ValueError(f"--vignetting is the darkening at the corners, between 0 (none) and 1, got {config.vignetting}")
    if config.fov_range is not None and not 20.0 <= config.fov_range[0] < config.fov_range[1] <= 150.0:
        raise ValueError(f"--fov-range is the narrowest and widest camera in degrees across, between 20 and 150, got {config.fov_range}")
    if config.fov_range is not None and config.look != "randomized":
        raise ValueError("--fov-range spreads the randomized look's cameras: it needs --look randomized (or --preset randomized)")
    if config.fov is not None and not 20.0 <= config.fov <= 150.0:
        raise ValueError(f"--fov is the horizontal field of view in degrees, between 20 and 150 for a pinhole render, got {config.fov}")
    if config.motion_blur is not None and not 0.0 <= config.motion_blur <= 1.0:
        raise ValueError(f"--motion-blur is the fraction of the frame interval the shutter is open, between 0 and 1, got {config.motion_blur}")
    if replay:
        read_replay_poses(config.motion.split(":", 1)[1])
    if config.textures:
        texture_files(config.textures)


def read_replay_poses(path: str) -> np.ndarray:
    """The camera-to-world poses a replay follows: a KITTI pose file, whose world has y down, as the
    street is laid. Other formats are named as such, since their worlds need not."""
    from ..io import FormatError

    try:
        return read_kitti_poses(path).poses
    except FormatError as e:
        if "TUM" not in e.message:
            raise
        raise FormatError(e.path, e.line, "--motion replay: follows a KITTI pose file (12 numbers a line, camera-to-world "
                          "with y down, as KITTI's poses/NN.txt); this line has 8, as a TUM file (t x y z qx qy qz qw) "
                          "has, whose world need not have y down") from None


def texture_files(folder: str) -> list[Path]:
    """The photos of ``--textures``: .png/.jpg/.jpeg files in the folder, in name order."""
    root = Path(folder)
    if not root.is_dir():
        raise FileNotFoundError(f"--textures {folder}: not a folder (give a folder of photos)")
    files = sorted(p for p in root.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise FileNotFoundError(f"--textures {folder}: no .png or .jpg photos in it")
    return files


def prepare_output(out: Path, overwrite: bool) -> None:
    """Refuse to write into a folder that holds anything, unless ``overwrite``."""
    if out.exists() and not out.is_dir():
        raise FileExistsError(f"{out} is a file; --out must be a folder (the KITTI root to write)")
    if out.exists() and any(out.iterdir()):
        if not overwrite:
            raise FileExistsError(f"{out} already holds data; pass --overwrite to replace it")
        for sub in ("sequences", "poses"):
            shutil.rmtree(out / sub, ignore_errors=True)
        (out / "manifest.json").unlink(missing_ok=True)
    out.mkdir(parents=True, exist_ok=True)


def config_record(config: SynthConfig) -> dict:
    """``config`` as the manifest keeps it; the cameras' fields of view only where given, so that a
    render without them writes the manifest it wrote before they existed."""
    return {k: v for k, v in asdict(config).items() if not (k in ("fov", "fov_range") and v is None)}


def generate_dataset(out: str | Path, config: SynthConfig, workers: int = 1, overwrite: bool = False, progress: bool = True, chunk: int = 25) -> dict:
    """Render every sequence of ``config`` into ``out``; returns the manifest."""
    from tqdm import tqdm

    out = Path(out)
    check_config(config)
    prepare_output(out, overwrite)
    counts = config.frame_counts()
    manifest = {"generator": "clvo synth", "version": __version__, "seed": config.seed, "config": config_record(config), "sequences": {}}
    tasks = []
    _SEQUENCES.clear()
    for i, (name, n) in enumerate(zip(config.sequences, counts)):
        seq = SequenceRenderer(config, i, n, out)
        seq.write_metadata()
        _SEQUENCES[(str(out), i)] = seq
        n = len(seq.path)
        steps = np.linalg.norm(np.diff(seq.path.poses[:, :3, 3], axis=0), axis=1)
        manifest["sequences"][name] = {"frames": n, "motion": seq.path.kind, "path_length_m": round(float(steps.sum()), 3)}
        if seq.look != PLAIN:
            manifest["sequences"][name]["look"] = asdict(seq.look)
        if seq.path.kind == "replay":
            grade, first, last = steepest_grade(seq.path)
            manifest["sequences"][name]["steepest_grade"] = {"grade": round(grade, 3), "frames": [first, last]}
        tasks += [(config, i, n, str(out), s, min(s + chunk, n)) for s in range(0, n, chunk)]
    total = sum(t[5] - t[4] for t in tasks)
    bar = tqdm(total=total, unit="frame", desc="clvo synth", disable=not progress, mininterval=1.0)
    if workers <= 1:
        for t in tasks:
            bar.update(_render_chunk(t))
    else:
        import multiprocessing as mp

        with mp.get_context("fork").Pool(workers) as pool:
            for done in pool.imap_unordered(_render_chunk, tasks):
                bar.update(done)
    bar.close()
    _SEQUENCES.clear()
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest


def check_size(height: int, width: int) -> None:
    bad = [f"{name} {v}" for name, v in (("height", height), ("width", width)) if v % 64]
    if bad:
        rounded = f"{max(64, round(height / 64) * 64)}x{max(64, round(width / 64) * 64)}"
        raise ValueError(f"size {height}x{width}: {' and '.join(bad)} not a multiple of 64, which the flow networks need; "
                         f"use --size {rounded} (or --round-size)")


def render_sequence(config: SynthConfig, index: int = 0, n_frames: int | None = None):
    """In memory, for tests and notebooks: (path, renderer, [(rgb uint8, hits), ...])."""
    n = n_frames or config.frame_counts()[index]
    seq = SequenceRenderer(config, index, n, Path("."))
    frames = []
    for k in range(len(seq.path)):
        rgb, hits = seq.renderer.render(seq.path.poses[k], occluder_at(seq.path, k))
        frames.append((seq.photo.apply(rgb, k, seq.vignette), hits))
    return seq, frames
