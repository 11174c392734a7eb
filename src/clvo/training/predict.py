"""Whole-sequence inference: relative poses in chunks that carry the LSTM state, then the
trajectory (paper Eq. 1), and a checkpoint's trajectory files of whole sequences (clvo eval,
clvo reproduce)."""

from pathlib import Path

import numpy as np
import torch

from ..geometry import compose_trajectory, pose_to_matrix


@torch.no_grad()
def predict_relative(model, frames: np.ndarray, normalizer, chunk: int = 32, progress: bool = False) -> np.ndarray:
    """(N, H, W, 3) uint8 frames -> (N-1, 6) relative poses; memory is one chunk whatever N."""
    from tqdm import tqdm

    was_training = model.training
    model.eval()
    state, out = None, []
    device = next(model.parameters()).device
    for start in tqdm(range(0, len(frames) - 1, chunk), disable=not progress, desc="inference", unit="chunk"):
        x = normalizer(frames[start : start + chunk + 1])[None].to(device)
        poses, state = model(x, state, return_state=True)
        out.append(poses[0].cpu())
    model.train(was_training)
    return torch.cat(out).double().numpy()


def predict_relative_stream(vo, frames: np.ndarray, normalizer, progress: bool = False) -> np.ndarray:
    """(N, H, W, 3) uint8 frames -> (N-1, 6) relative poses by ``vo.step`` one frame at a time
    (an ``OnnxVO``, or a model), as ``clvo infer`` streams them."""
    from tqdm import tqdm

    vo.reset()
    out = [vo.step(normalizer(f[None])) for f in tqdm(frames, disable=not progress, desc="inference", unit="frame")]
    return torch.cat(out[1:]).double().numpy()


def trajectory_from_relative(rel: np.ndarray) -> np.ndarray:
    """(N-1, 6) relative pose vectors -> (N, 4, 4) camera-to-world poses, frame 0 at the identity."""
    return compose_trajectory(pose_to_matrix(torch.from_numpy(np.asarray(rel, np.float64)))).numpy()


def predict_sequences(checkpoint: Path, root: str, names: list[str], out: Path, camera: str = "auto", cache_dir: str | None = None,
                      progress: bool = False, device: str = "auto", runtime: str = "torch") -> dict[str, Path]:
    """A trained model's trajectory of each sequence, as KITTI pose files ``out/NN.txt``, run on
    ``device`` (``auto``: CUDA where present), or with ``runtime="onnx"`` exported once and
    streamed by ONNX Runtime on the CPU; decoded frames are cached where the run cached its
    training frames unless ``cache_dir`` says."""
    from ..io import write_kitti_poses
    from ..recordings.frames import FrameSpec
    from ..recordings.readers.kitti import find_sequence
    from .checkpoint import load_trained
    from .data import field_of_view_camera
    from .frame_cache import cached_frames

    if runtime not in ("torch", "onnx"):
        raise ValueError(f"runtime must be torch or onnx, got {runtime!r}")
    model, norm, cfg = load_trained(checkpoint, "cpu" if runtime == "onnx" else device)
    predict = lambda frames: predict_relative(model, frames, norm, progress=progress)
    if runtime == "onnx":
        from ..inference import onnx_of

        vo = onnx_of(model, norm.state(), cfg, device)
        predict = lambda frames: predict_relative_stream(vo, frames, norm, progress=progress)
    spec = FrameSpec.of(cfg)
    files = {}
    for name in names:
        seq = find_sequence(root, name, camera, need_poses=False)
        intrinsics = field_of_view_camera(seq, spec)
        frames = cached_frames(seq.images, spec, cache_dir or cfg["data"]["cache_dir"], name, progress, intrinsics)
        files[name] = write_kitti_poses(Path(out) / f"{name}.txt", trajectory_from_relative(predict(frames)))
    return files
