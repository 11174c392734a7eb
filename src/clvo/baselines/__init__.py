"""Classical VO baselines on OpenCV: a VISO2-M-like monocular VO with metric scale from the known
camera height, and a VISO2-S-like stereo VO."""

from .mono import MonoConfig, MonoVO
from .stereo import StereoConfig, StereoVO

__all__ = ["MonoConfig", "MonoVO", "StereoConfig", "StereoVO"]
