"""CL-VO: learning monocular visual odometry through geometry-aware curriculum learning.

Sub-packages, one concern each: ``geometry`` (SE(3) in torch), ``io`` (trajectory, calibration
and time-stamp files), ``evaluation`` (KITTI devkit metrics, ATE/RPE; numpy only) and ``cli``.
"""

__version__ = "0.1.0"
