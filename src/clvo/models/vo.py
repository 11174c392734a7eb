"""CL-VO (the paper's Fig. 1) and DeepVO (Wang et al. 2017): image sequences to relative poses.

Both map normalised images (B, T+1, 3, H, W) to relative poses (B, T, 6) (paper Eq. 2): every
consecutive pair goes through a CNN as one batch, the features through the pose regressor.
``step(frame)`` streams one frame at a time, carrying the LSTM state, with the same result.
"""

import torch
import torch.nn as nn

from ..geometry.checks import check_tensor
from .config import ModelConfig
from .flownet import DIV_FLOW, FlowNetC, FlowNetS, StageInput, upsample4
from .pose_regressor import PoseRegressor


def consecutive_pairs(images: torch.Tensor) -> torch.Tensor:
    """(B, T+1, 3, H, W) -> the T consecutive pairs of each clip, channels stacked: (B*T, 6, H, W)."""
    return torch.cat([images[:, :-1], images[:, 1:]], 2).flatten(0, 1)


class _SequenceVO(nn.Module):
    """Pairs -> features -> LSTM; subclasses define ``pair_features``."""

    def __init__(self, config: ModelConfig, feature_channels: int):
        super().__init__()
        self.config = config
        n_features = feature_channels * (config.height // 64) * (config.width // 64)
        self.regressor = PoseRegressor(n_features, config.lstm_hidden, config.lstm_layers, config.dropout)
        self._last = None
        self._state = None
        self.feature_cache = None  # a PairFeatureCache while a frozen cascade trains (training.module); never saved

    def pair_features(self, pairs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def flow_modules(self) -> list[nn.Module]:
        """The flow network(s) ``freeze_flow`` fixes: CL-VO's cascade, DeepVO's encoder."""
        raise NotImplementedError

    def freeze_flow(self, frozen: bool = True) -> None:
        for m in self.flow_modules():
            m.requires_grad_(not frozen)

    def _check(self, images: torch.Tensor) -> None:
        if not isinstance(images, torch.Tensor) or images.dim() != 5 or images.shape[2] != 3 or images.shape[1] < 2:
            raise ValueError(f"images must be (B, T+1, 3, H, W) with T >= 1, got {tuple(getattr(images, 'shape', ())) or type(images).__name__}")
        if not images.is_floating_point():
            raise ValueError(f"images must be a floating-point tensor (normalised RGB), got dtype {images.dtype}")
        if images.shape[-2:] != (self.config.height, self.config.width):
            raise ValueError(f"images are {images.shape[-2]}x{images.shape[-1]}, the model takes {self.config.height}x{self.config.width}")

    def forward(self, images: torch.Tensor, state=None, return_state: bool = False):
        self._check(images)
        B, T1 = images.shape[:2]
        feats = self.pair_features(consecutive_pairs(images)) if self.feature_cache is None else self.feature_cache(self.pair_features, images)
        feats = feats.reshape(B, T1 - 1, -1)
        poses, state = self.regressor(feats, state)
        return (poses, state) if return_state else poses

    def reset(self) -> None:
        self._last, self._state = None, None

    @torch.no_grad()
    def step(self, frame: torch.Tensor) -> torch.Tensor | None:
        """Feed one normalised frame (B, 3, H, W); returns the pose of it relative to the previous
        frame (B, 6), or None for the first frame. Memory is constant in sequence length."""
        check_tensor(frame, "frame", (3, self.config.height, self.config.width), leading=1)
        if self._last is None:
            self._last = frame
            return None
        poses, self._state = self.forward(torch.stack([self._last, frame], 1), self._state, return_state=True)
        self._last = frame
        return poses[:, 0]


class CLVO(_SequenceVO):
    """FlowNet2-C -> FlowNet2-S -> FlowNet2-S without refinement, its conv6_1 features into two
    LSTM layers and a fully connected layer. Sub-module names equal FlowNet2-CSS's, so its
    weights copy in key by key (``clvo.models.checkpoints``)."""

    def __init__(self, config: ModelConfig):
        w = config.width_mult
        flownetc = FlowNetC(w, config.max_displacement, config.stride2, config.corr_impl)
        super().__init__(config, flownetc.conv6_1[0].out_channels)
        self.flownetc = flownetc
        self.stage_input = StageInput()
        self.flownets_1 = FlowNetS(12, w)
        self.flownets_2 = FlowNetS(12, w, decoder=False)
        if config.freeze_flow:
            self.freeze_flow()

    def flow_modules(self):
        return [self.flownetc, self.flownets_1, self.flownets_2]

    def pair_features(self, pairs: torch.Tensor) -> torch.Tensor:
        return self.flow_and_features(pairs)[1]

    def flow_and_features(self, pairs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(FlowNet2-CS's flow (B, 2, H, W) in pixels, the features the LSTM reads (B, F)) of
        stacked pairs (B, 6, H, W): the cascade's one pass, for ``clvo adapt`` as for the pose.
        With ``grad_checkpoint`` a fine-tuned cascade keeps only each stage's input for backward
        and recomputes the rest there (less memory a pair, one more forward of the cascade)."""
        stages = (self._stage_c, self._stage_s1, self._stage_s2)
        if self.config.grad_checkpoint and torch.is_grad_enabled() and any(p.requires_grad for p in self.flownetc.parameters()):
            from torch.utils.checkpoint import checkpoint

            stages = tuple(lambda *a, f=f: checkpoint(f, *a, use_reentrant=False) for f in stages)
        flow = stages[0](pairs)
        flow = stages[1](pairs, flow)
        return flow, stages[2](pairs, flow)

    def cascade_flow(self, pairs: torch.Tensor) -> torch.Tensor:
        """FlowNet2-CS's flow (B, 2, H, W) in pixels of stacked pairs (B, 6, H, W), without the last
        stage: what ``clvo adapt`` trains the cascade on."""
        return self._stage_s1(pairs, self._stage_c(pairs))

    def _stage_c(self, pairs):
        return upsample4(self.flownetc(pairs)[0] * DIV_FLOW)

    def _stage_s1(self, pairs, flow):
        return upsample4(self.flownets_1(self.stage_input(pairs, flow))[0] * DIV_FLOW)

    def _stage_s2(self, pairs, flow):
        return self.flownets_2.encode(self.stage_input(pairs, flow)).flatten(1)


class DeepVO(_SequenceVO):
    """DeepVO: FlowNetS's encoder conv1..conv6 on the stacked pair (6 channels), two LSTM layers,
    dropout and a fully connected layer (Wang et al., ICRA 2017). Its authors start the encoder
    from FlowNetS's flow training (``copy_flownets_into_deepvo``); ``freeze_flow`` keeps it fixed,
    as CL-VO's cascade."""

    def __init__(self, config: ModelConfig):
        encoder = FlowNetS(6, config.width_mult, decoder=False, conv6_1=False)
        super().__init__(config, encoder.out_channels)
        self.encoder = encoder
        if config.freeze_flow:
            self.freeze_flow()

    def flow_modules(self):
        return [self.encoder]

    def pair_features(self, pairs: torch.Tensor) -> torch.Tensor:
        return self.encoder.encode(pairs).flatten(1)


def build_model(config: ModelConfig) -> _SequenceVO:
    models = {"clvo": CLVO, "deepvo": DeepVO}
    if config.name not in models:
        raise ValueError(f"model must be one of {sorted(models)}, got {config.name!r}")
    return models[config.name](config)
