"""CL-VO: learning monocular visual odometry through geometry-aware curriculum learning.

Sub-packages, one concern each (conventions in docs/design.md):

- ``geometry``: rotations and rigid transforms, torch (batched, differentiable) and numpy; geodetic
  conversions for GPS tracks.
- ``io``: trajectory, calibration and time-stamp files (KITTI, TUM, EuRoC, GPS), atomic writes.
- ``recordings``: a camera's frames, time stamps, intrinsics and poses as every reader returns
  them, the one frame path a model's input comes through, conversion to KITTI's layout.
- ``synth``: the procedural world with exact ground truth (``clvo synth``).
- ``models``: FlowNet2 and its CUDA operations in PyTorch, CL-VO, DeepVO, checkpoints.
- ``losses``: the bounded pose regression loss (Eq. 3-6) and FlowNet2's multi-scale flow loss.
- ``curriculum``: the geometry-aware curriculum's stages and switching.
- ``training``: Lightning training of the VO models and of the flow prior: datasets, sampler,
  frame cache and flow pairs, configs, checkpoints.
- ``inference``: a trained model as an ONNX step graph, streamed by ONNX Runtime (fast CPU inference).
- ``adaptation``: self-supervised fine-tuning on a target camera's unlabeled frames.
- ``baselines``: classical VO (VISO2-M-like mono, VISO2-S-like stereo).
- ``evaluation``: KITTI devkit metrics, ATE/RPE, flow metrics, reports, plots and the saved result
  (``result.zip``) that ``clvo compare`` reads.
- ``experiments``: the plans of ``clvo reproduce``, their runs and report.
- ``cli``: the ``clvo`` commands.
"""

__version__ = "0.1.0"
