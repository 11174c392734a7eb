"""``clvo adapt``'s cascade stage: the unsupervised flow loss and the cascade's adaptation on frames
whose flow is known by construction (a texture moved by a known shift under changing exposure)."""

import json

import numpy as np
import pytest
import torch

from clvo.adaptation.config import AdaptConfig
from clvo.adaptation.flow_losses import unsupervised_flow_loss
from clvo.models.ops import warp

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def _texture(h: int, w: int, seed: int) -> torch.Tensor:
    """(1, 1, h, w) smooth random texture in [0.1, 0.9]: noise at three scales."""
    g = torch.Generator().manual_seed(seed)
    img = sum(torch.nn.functional.interpolate(torch.rand(1, 1, h // s, w // s, generator=g), (h, w), mode="bicubic", align_corners=False)
              for s in (2, 4, 8))
    return 0.1 + 0.8 * (img - img.min()) / (img.max() - img.min())


def _flow(h: int, w: int, u: float, v: float) -> torch.Tensor:
    return torch.tensor([u, v]).view(1, 2, 1, 1).expand(1, 2, h, w).contiguous()


def test_the_census_loss_is_lowest_at_the_true_flow_under_an_exposure_change():
    """I1 is I2 moved by a known flow (whole pixels, so that the move adds no interpolation blur),
    then darkened and offset (a camera's exposure): the census term at the true flow is a small
    fraction of that at zero flow or a pixel off."""
    h, w = 64, 192
    g2 = _texture(h, w, 0)
    fw, bw = _flow(h, w, 2.0, 1.0), _flow(h, w, -2.0, -1.0)
    g1 = 0.7 * warp(g2, fw) + 0.05

    def census(f, b):
        return float(unsupervised_flow_loss(g1, g2, f, b, smooth_weight=0.0)[1]["census"])

    true = census(fw, bw)
    assert true < 0.05 * census(torch.zeros_like(fw), torch.zeros_like(bw))
    assert true < 0.1 * census(fw + _flow(h, w, 1.0, 0.0), bw - _flow(h, w, 1.0, 0.0))
    loss_smooth, terms = unsupervised_flow_loss(g1, g2, fw, bw, smooth_weight=1.0)
    assert float(terms["smooth"]) < 1e-6 and float(terms["visible"]) > 0.9  # a uniform flow is smooth; most of it lands inside


def test_the_photometric_term_finds_the_flow_at_fixed_exposure_and_scores_an_exposure_change():
    """The same move without an exposure change: the photometric term at the true flow is a small
    fraction of that at zero flow or a pixel off, and the loss adds it at ``photo_weight``. With the
    exposure change it is no longer small at the true flow (the change itself, 0.3 of the texture's
    mean less 0.05), where the census term stays small: why census carries the loss on real cameras."""
    h, w = 64, 192
    g2 = _texture(h, w, 0)
    fw, bw = _flow(h, w, 2.0, 1.0), _flow(h, w, -2.0, -1.0)
    g1 = warp(g2, fw)

    def photo(a, f, b):
        return float(unsupervised_flow_loss(a, g2, f, b, smooth_weight=0.0)[1]["photo"])

    true = photo(g1, fw, bw)
    assert true < 0.05 * photo(g1, torch.zeros_like(fw), torch.zeros_like(bw))
    assert true < 0.2 * photo(g1, fw + _flow(h, w, 1.0, 0.0), bw - _flow(h, w, 1.0, 0.0))
    plain, terms = unsupervised_flow_loss(g1, g2, fw, bw, smooth_weight=0.0)
    weighted, _ = unsupervised_flow_loss(g1, g2, fw, bw, smooth_weight=0.0, photo_weight=3.0)
    assert float(weighted - plain) == pytest.approx(3.0 * float(terms["photo"]), rel=1e-4)
    dark = 0.7 * g1 + 0.05
    _, dark_terms = unsupervised_flow_loss(dark, g2, fw, bw, smooth_weight=0.0)
    assert float(dark_terms["photo"]) > 0.05 > 20 * true and float(dark_terms["census"]) < 0.05


def test_the_occlusion_mask_reads_the_backward_flow_where_the_forward_flow_lands():
    """Forward flow 2 px right everywhere; the backward flow brings pixels back only in the left half
    of image 2. A pixel is visible exactly where it lands in that half (x + 2 < W / 2), not where it
    starts, and never where it lands outside."""
    from clvo.adaptation.flow_losses import visible

    h, w = 8, 32
    fw = _flow(h, w, 2.0, 0.0)
    bw = _flow(h, w, -2.0, 0.0).clone()
    bw[..., w // 2 :] = 5.0
    m = visible(fw, bw, check=True)[0, 0]
    cols = torch.arange(w).expand(h, w)
    assert torch.equal(m.bool(), cols + 2 < w // 2)
    assert torch.equal(visible(fw, bw, check=False)[0, 0].bool(), cols + 2 <= w - 1)


def _clip(h: int, w: int, n: int, step: tuple[float, float]) -> np.ndarray:
    """(n, h, w, 3) uint8 frames of a texture moved by ``step`` px a frame (frame k is the texture
    read at x - k step, so the forward flow is ``step`` everywhere), the exposure changing from
    frame to frame."""
    m = 64
    big = _texture(h + 2 * m, w + 2 * m, 1)
    gains = np.random.default_rng(0).uniform(0.75, 1.25, n)
    frames = []
    for k in range(n):
        img = warp(big, _flow(h + 2 * m, w + 2 * m, -step[0] * k, -step[1] * k))[..., m : m + h, m : m + w] * float(gains[k])
        frames.append(np.repeat((img[0, 0].clamp(0, 1) * 255).round().byte().numpy()[..., None], 3, -1))
    return np.stack(frames)


@pytest.mark.slow(25)
def test_cascade_adaptation_learns_a_clips_flow_without_labels():
    """The shipped model's cascade, adapted on a clip's frames with the default loss (census and
    photometric, under the clip's exposure changes), moves its flow towards the true one (known by construction, never shown to it); the last stage's
    encoder, which no flow loss reaches, is left as it was."""
    from clvo.adaptation.cascade import adapt_cascade
    from clvo.training.checkpoint import load_trained

    model, norm, _ = load_trained(ROOT / "weights" / "clvo_tiny_synth.ckpt", "cpu")
    frames = _clip(64, 192, 12, (3.5, 0.5))
    x = norm(frames)

    def epe() -> float:
        with torch.no_grad():
            f = model.cascade_flow(torch.cat([x[:-1], x[1:]], 1))[..., 8:-8, 8:-8]
        return float((f - torch.tensor([3.5, 0.5]).view(1, 2, 1, 1)).norm(dim=1).mean())

    before, s2 = epe(), [p.clone() for p in model.flownets_2.parameters()]
    torch.manual_seed(0)
    model.train()
    log = adapt_cascade(model, frames, norm, AdaptConfig(cascade_steps=40, cascade_lr=1e-4, cascade_anchor=0.0), progress=False)
    assert model.training  # the mode it was in, as the weights' trainable flags below
    model.eval()
    after = epe()
    assert log["loss_after"]["census"] < log["loss_before"]["census"]
    assert after < 0.8 * before, (before, after)
    assert all(torch.equal(a, b) for a, b in zip(s2, model.flownets_2.parameters()))
    assert not any(p.requires_grad for p in model.flownetc.parameters())  # frozen again, as the checkpoint had it


def test_clvo_adapt_cascade_steps_change_the_cascade_in_the_written_checkpoint(tmp_path):
    from clvo.cli.main import main
    from clvo.models.checkpoints import clvo_model_state, safe_load

    from .conftest import shared

    src = shared("kitti_mini", "sequences", "06")
    ck = ROOT / "weights" / "clvo_tiny_synth.ckpt"
    out = tmp_path / "a"
    assert main(["adapt", "--checkpoint", str(ck), "--from", "kitti", str(src), "--out", str(out), "--steps", "1", "--cascade-steps", "2",
                 "--no-progress", "--device", "cpu"]) == 0
    log = json.loads((out / "adapt.json").read_text())
    assert log["cascade"]["steps"] == 2 and set(log["cascade"]["loss_before"]) == {"census", "photo", "smooth", "visible"}
    old, new = (clvo_model_state(safe_load(f)["state_dict"]) for f in (ck, out / "adapted.ckpt"))
    changed = {k.split(".")[0] for k in old if not torch.equal(old[k].float(), new[k].float())}
    assert {"flownetc", "flownets_1"} <= changed and "flownets_2" not in changed


def test_cascade_settings_are_checked():
    with pytest.raises(ValueError, match="cascade_steps"):
        AdaptConfig(cascade_steps=-1)
    with pytest.raises(ValueError, match="cascade_pairs"):
        AdaptConfig(cascade_pairs=0)
    with pytest.raises(ValueError, match="photo_weight"):
        AdaptConfig(photo_weight=-1.0)
