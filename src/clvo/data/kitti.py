"""KITTI-layout sequences for training and inference: image files, poses and relative targets."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import FormatError, check_pose_count, read_kitti_poses

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


def image_files(folder: Path) -> list[Path]:
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES) if folder.is_dir() else []
    if not files:
        raise FormatError(folder, None, "holds no .png or .jpg images")
    return files


def camera_folder(root: Path, name: str, camera: str) -> Path:
    """``image_2`` (colour) if present, else ``image_0`` (grey), unless ``camera`` names one."""
    seq = root / "sequences" / name
    if not seq.is_dir():
        raise FormatError(seq, None, "no such sequence folder (expected the KITTI layout <root>/sequences/NN)")
    if camera != "auto":
        return seq / camera
    for c in ("image_2", "image_0"):
        if (seq / c).is_dir():
            return seq / c
    raise FormatError(seq, None, "has neither image_2 nor image_0")


@dataclass
class SequenceFiles:
    name: str
    images: list[Path]
    poses: np.ndarray | None  # (N, 4, 4) or None where there is no ground truth
    poses_path: Path | None


def find_sequence(root: str | Path, name: str, camera: str = "auto", need_poses: bool = True) -> SequenceFiles:
    root = Path(root)
    folder = camera_folder(root, name, camera)
    images = image_files(folder)
    poses_path = root / "poses" / f"{name}.txt"
    if not poses_path.is_file():
        if need_poses:
            raise FormatError(poses_path, None, f"no ground-truth poses for sequence {name}")
        return SequenceFiles(name, images, None, None)
    poses = read_kitti_poses(poses_path).poses
    check_pose_count(poses_path, len(poses), folder, len(images))
    return SequenceFiles(name, images, poses, poses_path)


def relative_targets(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) absolute poses -> (N-1, 6) relative pose vectors of T_{t-1,t} (float32)."""
    import torch

    from ..geometry import matrix_to_pose, relative_poses

    return matrix_to_pose(relative_poses(torch.from_numpy(poses))).numpy().astype(np.float32)
