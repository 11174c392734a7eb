"""FlowNetC and FlowNetS (Dosovitskiy et al. 2015, as in NVIDIA's FlowNet2), and the FlowNet2-C,
-S, -CS and -CSS wrappers with NVIDIA's input handling.

At ``width=1`` the modules, their parameter names and shapes equal NVIDIA's flownet2-pytorch,
so its checkpoints load with ``strict=True``; ``width < 1`` scales every channel count (the
``tiny`` size) with the same code. The correlation keeps NVIDIA's pad 20 / displacement 20 /
stride 2 unless told otherwise.
"""

import torch
import torch.nn as nn
import torch.nn.functional as F

from ..geometry.checks import check_tensor
from .ops import channel_norm, correlation, warp

DIV_FLOW = 20.0
RGB_MAX = 255.0


def init_weights(module: nn.Module) -> None:
    """He initialisation for the LeakyReLU(0.1) stacks, zero biases. PyTorch's default leaves the
    conv6 features of a 10-layer FlowNet encoder nearly constant across inputs (their spread falls
    about 2.5x a layer), which stalls training from scratch; loading a checkpoint overwrites this."""
    for m in module.modules():
        if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d)):
            nn.init.kaiming_normal_(m.weight, a=0.1, mode="fan_in", nonlinearity="leaky_relu")
            if m.bias is not None:
                nn.init.zeros_(m.bias)


def _ch(c: int, width: float) -> int:
    return c if width == 1 else max(4, int(round(c * width)))


def conv(cin: int, cout: int, kernel: int = 3, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, kernel, stride, (kernel - 1) // 2, bias=True), nn.LeakyReLU(0.1, inplace=True))


def deconv(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.ConvTranspose2d(cin, cout, 4, 2, 1, bias=True), nn.LeakyReLU(0.1, inplace=True))


def predict_flow(cin: int) -> nn.Conv2d:
    return nn.Conv2d(cin, 2, 3, 1, 1, bias=True)


class _Decoder(nn.Module):
    """FlowNet's refinement: from conv6 back to 1/4 resolution, a flow at every scale.

    Parameters are registered on the owning network (NVIDIA's names have no prefix), so this is a
    mixin of methods, not a sub-module.
    """

    def _build_decoder(self, c2: int, c3: int, c4: int, c5: int, c6: int, width: float, up_bias: bool):
        d5, d4, d3, d2 = (_ch(c, width) for c in (512, 256, 128, 64))
        self.deconv5 = deconv(c6, d5)
        self.deconv4 = deconv(c5 + d5 + 2, d4)
        self.deconv3 = deconv(c4 + d4 + 2, d3)
        self.deconv2 = deconv(c3 + d3 + 2, d2)
        self.predict_flow6 = predict_flow(c6)
        self.predict_flow5 = predict_flow(c5 + d5 + 2)
        self.predict_flow4 = predict_flow(c4 + d4 + 2)
        self.predict_flow3 = predict_flow(c3 + d3 + 2)
        self.predict_flow2 = predict_flow(c2 + d2 + 2)
        self.upsampled_flow6_to_5 = nn.ConvTranspose2d(2, 2, 4, 2, 1, bias=up_bias)
        self.upsampled_flow5_to_4 = nn.ConvTranspose2d(2, 2, 4, 2, 1, bias=up_bias)
        self.upsampled_flow4_to_3 = nn.ConvTranspose2d(2, 2, 4, 2, 1, bias=up_bias)
        self.upsampled_flow3_to_2 = nn.ConvTranspose2d(2, 2, 4, 2, 1, bias=up_bias)

    def _decode(self, c2, c3, c4, c5, c6):
        flow6 = self.predict_flow6(c6)
        concat5 = torch.cat([c5, self.deconv5(c6), self.upsampled_flow6_to_5(flow6)], 1)
        flow5 = self.predict_flow5(concat5)
        concat4 = torch.cat([c4, self.deconv4(concat5), self.upsampled_flow5_to_4(flow5)], 1)
        flow4 = self.predict_flow4(concat4)
        concat3 = torch.cat([c3, self.deconv3(concat4), self.upsampled_flow4_to_3(flow4)], 1)
        flow3 = self.predict_flow3(concat3)
        concat2 = torch.cat([c2, self.deconv2(concat3), self.upsampled_flow3_to_2(flow3)], 1)
        flow2 = self.predict_flow2(concat2)
        return flow2, flow3, flow4, flow5, flow6


class FlowNetS(_Decoder, nn.Module):
    """FlowNetS on stacked inputs (6 channels for two images, 12 for a cascade stage).

    ``decoder=False`` keeps the encoder only (conv1..conv6_1): CL-VO's last stage and DeepVO.
    ``forward`` returns (flow2, ..., flow6) at 1/4..1/64 resolution in units of flow / 20, or
    ``encode`` the conv6_1 features.
    """

    def __init__(self, input_channels: int = 12, width: float = 1.0, decoder: bool = True, conv6_1: bool = True):
        super().__init__()
        c1, c2, c3, c4, c5, c6 = (_ch(c, width) for c in (64, 128, 256, 512, 512, 1024))
        self.conv1 = conv(input_channels, c1, 7, 2)
        self.conv2 = conv(c1, c2, 5, 2)
        self.conv3 = conv(c2, c3, 5, 2)
        self.conv3_1 = conv(c3, c3)
        self.conv4 = conv(c3, c4, stride=2)
        self.conv4_1 = conv(c4, c4)
        self.conv5 = conv(c4, c5, stride=2)
        self.conv5_1 = conv(c5, c5)
        self.conv6 = conv(c5, c6, stride=2)
        self.conv6_1 = conv(c6, c6) if conv6_1 else None
        self.out_channels = c6
        self.has_decoder = decoder
        if decoder:
            self._build_decoder(c2, c3, c4, c5, c6, width, up_bias=False)
        init_weights(self)

    def _features(self, x):
        c2 = self.conv2(self.conv1(x))
        c3 = self.conv3_1(self.conv3(c2))
        c4 = self.conv4_1(self.conv4(c3))
        c5 = self.conv5_1(self.conv5(c4))
        c6 = self.conv6(c5)
        if self.conv6_1 is not None:
            c6 = self.conv6_1(c6)
        return c2, c3, c4, c5, c6

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        return self._features(x)[-1]

    def forward(self, x: torch.Tensor):
        if not self.has_decoder:
            raise RuntimeError("this FlowNetS has no decoder: use encode()")
        return self._decode(*self._features(x))


class FlowNetC(_Decoder, nn.Module):
    """FlowNetC: a siamese conv1..conv3 on each image, their correlation, then FlowNetS's trunk."""

    def __init__(self, width: float = 1.0, max_displacement: int = 20, stride2: int = 2, corr_impl: str = "auto"):
        super().__init__()
        c1, c2, c3, c4, c5, c6 = (_ch(c, width) for c in (64, 128, 256, 512, 512, 1024))
        self.corr = Correlation(max_displacement, stride2, corr_impl)
        n_corr = self.corr.out_channels
        redir = _ch(32, width)
        self.conv1 = conv(3, c1, 7, 2)
        self.conv2 = conv(c1, c2, 5, 2)
        self.conv3 = conv(c2, c3, 5, 2)
        self.conv_redir = conv(c3, redir, 1, 1)
        self.conv3_1 = conv(redir + n_corr, c3)
        self.conv4 = conv(c3, c4, stride=2)
        self.conv4_1 = conv(c4, c4)
        self.conv5 = conv(c4, c5, stride=2)
        self.conv5_1 = conv(c5, c5)
        self.conv6 = conv(c5, c6, stride=2)
        self.conv6_1 = conv(c6, c6)
        self._build_decoder(c2, c3, c4, c5, c6, width, up_bias=True)
        init_weights(self)

    def forward(self, x: torch.Tensor):
        """x: (B, 6, H, W) normalised img1 and img2 -> (flow2, ..., flow6) in flow / 20."""
        B = x.shape[0]
        both = torch.cat([x[:, :3], x[:, 3:]], 0)  # the two streams share weights: one batch
        c2_both = self.conv2(self.conv1(both))
        c3_both = self.conv3(c2_both)
        c2a, c3a, c3b = c2_both[:B], c3_both[:B], c3_both[B:]
        corr = F.leaky_relu(self.corr(c3a, c3b), 0.1)
        c3 = self.conv3_1(torch.cat([self.conv_redir(c3a), corr], 1))
        c4 = self.conv4_1(self.conv4(c3))
        c5 = self.conv5_1(self.conv5(c4))
        c6 = self.conv6_1(self.conv6(c5))
        return self._decode(c2a, c3, c4, c5, c6)


def check_pair(inputs: torch.Tensor) -> None:
    """FlowNet2's input: (B, 3, 2, H, W), RGB 0..255, H and W multiples of 64."""
    check_tensor(inputs, "inputs", (3, 2, None, None), leading=1)
    if inputs.shape[-2] % 64 or inputs.shape[-1] % 64:
        raise ValueError(f"inputs are {inputs.shape[-2]}x{inputs.shape[-1]}: FlowNet2 needs both sides multiples of 64")


def nvidia_normalize(inputs: torch.Tensor) -> torch.Tensor:
    """NVIDIA's input handling: (B, 3, 2, H, W) in 0..255 -> (B, 6, H, W), less one mean per
    sample and colour channel (over both frames), over 255, img1 RGB then img2 RGB."""
    B = inputs.shape[0]
    mean = inputs.reshape(B, 3, -1).mean(-1).view(B, 3, 1, 1, 1)
    x = (inputs - mean) / RGB_MAX
    return torch.cat([x[:, :, 0], x[:, :, 1]], 1)


def upsample4(flow: torch.Tensor, mode: str = "bilinear") -> torch.Tensor:
    if mode == "nearest":
        return F.interpolate(flow, scale_factor=4, mode="nearest")
    return F.interpolate(flow, scale_factor=4, mode="bilinear", align_corners=False)


class Correlation(nn.Module):
    """The correlation layer as a module (no parameters), so that hooks can observe it."""

    def __init__(self, max_displacement: int = 20, stride2: int = 2, impl: str = "auto"):
        super().__init__()
        self.max_displacement, self.stride2, self.impl = max_displacement, stride2, impl
        self.out_channels = (2 * (max_displacement // stride2) + 1) ** 2

    def forward(self, f1, f2):
        return correlation(f1, f2, self.max_displacement, self.stride2, self.impl)


class StageInput(nn.Module):
    """The 12 channels of a cascade stage: img1, img2, img2 warped by ``flow`` (pixels),
    flow / 20 and the brightness error |img1 - warped| (FlowNet2, Sec. 3 and Fig. 2)."""

    def forward(self, x: torch.Tensor, flow: torch.Tensor) -> torch.Tensor:
        warped = warp(x[:, 3:], flow)
        return torch.cat([x, warped, flow / DIV_FLOW, channel_norm(x[:, :3] - warped)], 1)


class FlowNet2C(FlowNetC):
    """NVIDIA's FlowNet2-C: forward((B, 3, 2, H, W) in 0..255) -> flow (B, 2, H, W) in pixels."""

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        check_pair(inputs)
        return upsample4(super().forward(nvidia_normalize(inputs))[0] * DIV_FLOW)


class FlowNet2S(FlowNetS):
    """NVIDIA's FlowNet2-S (FlowNetS on the 6-channel pair): the network DeepVO's encoder is."""

    def __init__(self, width: float = 1.0):
        super().__init__(input_channels=6, width=width)

    def outputs(self, x: torch.Tensor):
        """(flow2, ..., flow6) in flow / 20 of normalised pairs (B, 6, H, W): what the multi-scale loss reads."""
        return FlowNetS.forward(self, x)

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        check_pair(inputs)
        return upsample4(super().forward(nvidia_normalize(inputs))[0] * DIV_FLOW)


class FlowNet2CS(nn.Module):
    """FlowNet2-C followed by one FlowNet2-S refinement stage."""

    stages = 1

    def __init__(self, width: float = 1.0, max_displacement: int = 20, stride2: int = 2, corr_impl: str = "auto"):
        super().__init__()
        self.flownetc = FlowNetC(width, max_displacement, stride2, corr_impl)
        self.stage_input = StageInput()
        self.flownets_1 = FlowNetS(12, width)
        if self.stages == 2:
            self.flownets_2 = FlowNetS(12, width)

    def flows(self, x: torch.Tensor) -> list[torch.Tensor]:
        """Full-resolution pixel flows of every stage for normalised (B, 6, H, W) pairs."""
        flow = upsample4(self.flownetc(x)[0] * DIV_FLOW)
        out = [flow]
        nets = [self.flownets_1] + ([self.flownets_2] if self.stages == 2 else [])
        for i, net in enumerate(nets, start=1):
            flow = upsample4(net(self.stage_input(x, flow))[0] * DIV_FLOW, "nearest" if i == 2 else "bilinear")
            out.append(flow)
        return out

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        check_pair(inputs)
        return self.flows(nvidia_normalize(inputs))[-1]


class FlowNet2CSS(FlowNet2CS):
    """FlowNet2-C followed by two FlowNet2-S stages; the last upsamples by nearest neighbour."""

    stages = 2
