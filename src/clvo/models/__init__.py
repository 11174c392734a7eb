"""The paper's networks: FlowNet2 (pure PyTorch, NVIDIA checkpoint compatible), CL-VO and DeepVO."""

from .checkpoints import copy_flownet2css_into_clvo, copy_flownets_into_deepvo, flownet2_geometry, load_flownet2, read_state_dict, save_flownet2
from .config import SIZES, ModelConfig, model_config
from .flownet import FlowNet2C, FlowNet2CS, FlowNet2CSS, FlowNet2S, FlowNetC, FlowNetS
from .ops import channel_norm, correlation, warp
from .pose_regressor import PoseRegressor
from .vo import CLVO, DeepVO, build_model

__all__ = [
    "CLVO",
    "DeepVO",
    "FlowNet2C",
    "FlowNet2CS",
    "FlowNet2CSS",
    "FlowNet2S",
    "FlowNetC",
    "FlowNetS",
    "ModelConfig",
    "PoseRegressor",
    "SIZES",
    "build_model",
    "channel_norm",
    "copy_flownet2css_into_clvo",
    "copy_flownets_into_deepvo",
    "flownet2_geometry",
    "correlation",
    "load_flownet2",
    "model_config",
    "read_state_dict",
    "save_flownet2",
    "warp",
]
