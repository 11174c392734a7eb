"""Readers of the data sets users bring; each returns a :class:`clvo.recordings.recording.Recording`."""

from .euroc import read_euroc
from .folder import read_image_folder, read_video
from .kitti import read_kitti
from .malaga import read_malaga
from .mocap import MocapColumns, read_mocap, read_mocap_csv
from .tum import read_tum_rgbd

READERS = ("kitti", "tum", "euroc", "malaga", "mocap", "folder", "video")

__all__ = ["READERS", "MocapColumns", "read_euroc", "read_image_folder", "read_kitti", "read_malaga", "read_mocap", "read_mocap_csv",
           "read_tum_rgbd", "read_video"]
