"""FlowNet2 against NVIDIA's layout and reference outputs; CL-VO and DeepVO behaviour."""

import json
import sys

import pytest
import torch
import torch.nn.functional as F

from clvo.models import (
    CLVO,
    FlowNet2C,
    FlowNet2CS,
    FlowNet2CSS,
    FlowNet2S,
    build_model,
    channel_norm,
    copy_flownet2css_into_clvo,
    correlation,
    load_flownet2,
    model_config,
    warp,
)
from clvo.models.flownet import nvidia_normalize
from clvo.models.ops import correlation_allpairs, correlation_loop, correlation_rows

from .conftest import shared

CLASSES = {"FlowNet2C": FlowNet2C, "FlowNet2S": FlowNet2S, "FlowNet2CS": FlowNet2CS, "FlowNet2CSS": FlowNet2CSS}
# NVIDIA's parameter counts (../shared/reference/flownet2/README.md).
NVIDIA_PARAMS = {"FlowNet2C": 39_175_298, "FlowNet2S": 38_676_506, "FlowNet2CS": 77_870_620, "FlowNet2CSS": 116_565_942}


@pytest.fixture(scope="module")
def ref():
    base = shared("..", "reference", "flownet2")
    sys.path.insert(0, str(base / "regen"))
    from regen_weights import regen_state

    keys = json.loads((base / "flownet2_state_dict_keys.json").read_text())
    return {"base": base, "keys": keys, "regen": regen_state, "input": torch.load(base / "input.pt")}


def regen_model(ref, name):
    m = CLASSES[name]().eval()
    m.load_state_dict(ref["regen"](ref["keys"][name]["keys"]), strict=True)
    return m


@pytest.mark.parametrize("name", list(CLASSES))
def test_state_dict_keys_and_shapes_equal_nvidia(ref, name):
    m = CLASSES[name]()
    ours = [[k, list(v.shape)] for k, v in m.state_dict().items()]
    assert ours == ref["keys"][name]["keys"]
    assert sum(p.numel() for p in m.parameters()) == NVIDIA_PARAMS[name] == ref["keys"][name]["num_params"]
    assert not list(m.buffers())


@pytest.mark.parametrize("name", list(CLASSES))
def test_flow_equals_nvidia_reference(ref, name):
    m = regen_model(ref, name)
    expected = torch.load(ref["base"] / "regen" / f"{name}_output.pt")
    with torch.no_grad():
        flow = m(ref["input"])
    assert flow.shape == (1, 2, 128, 192)
    assert (flow - expected["flow"]).abs().max() < 1e-4  # pixels
    assert expected["flow"].abs().max() > 1.0  # a real flow, not zeros


def test_warp_weights_keep_float32_precision_at_any_width():
    """Bilinear weights from x + u lose ulp(W) / 2 (6e-5 px at W = 1024) in float32; from the flow's
    own fraction they do not. On a smooth image of unit slope the warp must match float64 to
    well below that."""
    H, W = 4, 1024
    g = torch.Generator().manual_seed(0)
    x = torch.arange(W, dtype=torch.float64)
    img = torch.sin(x / 3.0).expand(1, 1, H, W).contiguous()
    flow = torch.rand(1, 2, H, W, generator=g, dtype=torch.float64) * 6 - 3
    exact = warp(img, flow)
    err = (warp(img.float(), flow.float()).double() - exact)[..., 8:-8].abs().max()
    assert err < 1e-6, err  # 1.4e-7 here; 9.9e-6 with weights from x + u


@pytest.mark.parametrize("shape", [(2, 3, 2, 192, 256), (1, 3, 2, 128, 1024)])
def test_flownet2css_float32_stays_within_1e4_px_of_float64(ref, shape):
    """Weights regenerated with NVIDIA's recipe at another seed (1) and inputs of other sizes:
    float32 within 1e-4 px of the same module in float64 (NVIDIA's float32 is within 3e-5 of
    float64; before the warp fix ours drifted by 1.2e-4 at width 1024)."""
    m = FlowNet2CSS().eval()
    m.load_state_dict(ref["regen"](ref["keys"]["FlowNet2CSS"]["keys"], seed=1), strict=True)
    x = torch.rand(shape, generator=torch.Generator().manual_seed(7)) * 255
    with torch.no_grad():
        f32 = m(x)
        f64 = m.double()(x.double())
    assert f64.abs().max() > 1.0
    assert (f32.double() - f64).abs().max() < 1e-4


def _capture(module, store, name, index=None):
    def hook(_, __, out):
        store.setdefault(name, []).append((out[index] if index is not None else out).detach().clone())

    return module.register_forward_hook(hook)


def test_intermediates_equal_nvidia_reference(ref):
    for name in CLASSES:
        m = regen_model(ref, name)
        got = {}
        if name in ("FlowNet2C", "FlowNet2S"):
            if name == "FlowNet2C":
                _capture(m.corr, got, "corr_before_activation")
            _capture(m.conv6_1, got, "conv6_1")
            _capture(m.predict_flow2, got, "predict_flow2")
        else:
            _capture(m.flownetc.corr, got, "flownetc.corr_before_activation")
            _capture(m.flownetc.predict_flow2, got, "flownetc.flow2_raw")
            _capture(m.stage_input, got, "concat")
            _capture(m.flownets_1.conv6_1, got, "flownets_1.conv6_1")
            _capture(m.flownets_1.predict_flow2, got, "flownets_1.flow2_raw")
            if name == "FlowNet2CSS":
                _capture(m.flownets_2.predict_flow2, got, "flownets_2.flow2_raw")
        with torch.no_grad():
            m(ref["input"])
        got = {k: v[0] if len(v) == 1 else v for k, v in got.items()}
        if "concat" in got:
            c = got.pop("concat")
            c1 = c[0] if isinstance(c, list) else c
            got["flownets_1.input_concat1"] = c1
            got["resample1_warped_img2"] = c1[:, 6:9]
            got["flownetc_flow"] = c1[:, 9:11] * 20
            got["brightness_error1"] = c1[:, 11:12]
            if name == "FlowNet2CSS":
                got["flownets_2.input_concat2"] = c[1]
                got["resample2_warped_img2"] = c[1][:, 6:9]
                got["brightness_error2"] = c[1][:, 11:12]
        expected = torch.load(ref["base"] / "regen" / f"{name}_intermediates.pt")
        checked = 0
        for key, want in expected.items():
            if key not in got:
                continue
            scale = max(1.0, want.abs().max().item())
            assert (got[key] - want).abs().max().item() < 1e-4 * scale, f"{name} {key}"
            checked += 1
        assert checked >= {"FlowNet2C": 3, "FlowNet2S": 2}.get(name, 8), name


def naive_correlation(f1, f2, d, s):
    """Textbook loops: channel (dy/s + r)(2r + 1) + (dx/s + r), mean over channels, zero padding."""
    B, C, H, W = f1.shape
    r = d // s
    out = torch.zeros(B, (2 * r + 1) ** 2, H, W, dtype=f1.dtype)
    for i, dy in enumerate(range(-r, r + 1)):
        for j, dx in enumerate(range(-r, r + 1)):
            for y in range(H):
                for x in range(W):
                    yy, xx = y + dy * s, x + dx * s
                    if 0 <= yy < H and 0 <= xx < W:
                        out[:, i * (2 * r + 1) + j, y, x] = (f1[:, :, y, x] * f2[:, :, yy, xx]).mean(1)
    return out


@pytest.mark.parametrize("impl", ["allpairs", "rows", "loop"])
def test_correlation_equals_naive_loop_and_nvidia(ref, impl):
    g = torch.Generator().manual_seed(0)
    f1, f2 = torch.randn(2, 5, 6, 9, generator=g, dtype=torch.float64), torch.randn(2, 5, 6, 9, generator=g, dtype=torch.float64)
    torch.testing.assert_close(correlation(f1, f2, 4, 2, impl), naive_correlation(f1, f2, 4, 2), atol=1e-12, rtol=0)
    ops = torch.load(ref["base"] / "ops" / "op_reference.pt")["correlation"]
    out = correlation(ops["input1"], ops["input2"], 20, 2, impl)
    assert out.shape == (1, 441, 16, 24)
    assert (out - ops["output"]).abs().max() < 1e-5


def test_correlation_peak_lands_in_the_displacement_channel():
    f1 = torch.zeros(1, 1, 12, 12)
    f2 = torch.zeros(1, 1, 12, 12)
    f1[0, 0, 5, 5] = 1.0
    f2[0, 0, 5 + 4, 5 - 2] = 1.0  # dy = +4, dx = -2 with stride 2: (dy/2 + 10) * 21 + (dx/2 + 10)
    out = correlation(f1, f2, 20, 2, "allpairs")
    assert out[0, :, 5, 5].argmax().item() == (2 + 10) * 21 + (-1 + 10)


@pytest.mark.parametrize("impl", [correlation_loop, correlation_rows])
def test_correlation_gradients_equal_all_pairs(impl):
    f1 = torch.randn(1, 3, 5, 6, dtype=torch.float64, requires_grad=True)
    f2 = torch.randn(1, 3, 5, 6, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda a, b: impl(a, b, 4, 2), (f1, f2))
    g1 = torch.autograd.grad(correlation_allpairs(f1, f2, 4, 2).square().sum(), (f1, f2))
    g2 = torch.autograd.grad(impl(f1, f2, 4, 2).square().sum(), (f1, f2))
    for a, b in zip(g1, g2):
        torch.testing.assert_close(a, b)


def test_correlation_auto_takes_rows_above_the_all_pairs_limit(monkeypatch):
    """Large feature maps (KITTI at full size: 48x160 at FlowNetC's 1/8) take the vectorised row
    form, not a loop over the 441 displacements."""
    import clvo.models.ops as ops

    called = []
    monkeypatch.setattr(ops, "correlation_rows", lambda *a: called.append("rows") or correlation_rows(*a))
    monkeypatch.setattr(ops, "correlation_loop", lambda *a: called.append("loop") or correlation_loop(*a))
    f = torch.randn(1, 2, 8, ops.ALLPAIRS_MAX_POSITIONS // 8 + 1)
    ops.correlation(f, f, 4, 2)
    assert called == ["rows"]


def test_warp_equals_resample2d_and_grid_sample(ref):
    ops = torch.load(ref["base"] / "ops" / "op_reference.pt")
    r = ops["resample2d"]
    assert (warp(r["img"], r["flow"]) - r["output"]).abs().max() < 1e-5
    img, flow = r["img"].double(), r["flow"].double()
    H, W = flow.shape[-2:]
    ys, xs = torch.meshgrid(torch.arange(H, dtype=torch.float64), torch.arange(W, dtype=torch.float64), indexing="ij")
    grid = torch.stack([(xs + flow[:, 0]) / (W - 1) * 2 - 1, (ys + flow[:, 1]) / (H - 1) * 2 - 1], -1)
    gs = F.grid_sample(img, grid, padding_mode="border", align_corners=True)
    assert (warp(img, flow) - gs).abs().max() < 1e-12
    n = ops["channelnorm"]
    assert (channel_norm(n["input"]) - n["output"]).abs().max() < 1e-6


def test_loader_accepts_pth_tar_and_bare_state_dicts(ref, tmp_path):
    sd = ref["regen"](ref["keys"]["FlowNet2CSS"]["keys"])
    torch.save({"arch": "FlowNet2CSS", "epoch": 1, "state_dict": sd, "best_EPE": 1.5}, tmp_path / "css.pth.tar")
    m = load_flownet2(tmp_path / "css.pth.tar")
    assert isinstance(m, FlowNet2CSS) and not m.training
    with torch.no_grad():
        flow = m(ref["input"])
    expected = torch.load(ref["base"] / "regen" / "FlowNet2CSS_output.pt")["flow"]
    assert (flow - expected).abs().max() < 1e-4
    c = ref["regen"](ref["keys"]["FlowNet2C"]["keys"])
    torch.save(c, tmp_path / "c.pth")
    assert isinstance(load_flownet2(tmp_path / "c.pth"), FlowNet2C)
    assert isinstance(load_flownet2(ref["regen"](ref["keys"]["FlowNet2S"]["keys"])), FlowNet2S)
    assert type(load_flownet2(ref["regen"](ref["keys"]["FlowNet2CS"]["keys"]))) is FlowNet2CS


def test_loader_reads_the_old_torch_format_nvidia_wrote(ref, tmp_path):
    """NVIDIA's checkpoints were written by PyTorch 0.4 before torch.save's zip format: the legacy
    pickle stream (protocol 2), an OrderedDict state_dict, storages located on ``cuda:0`` and
    ``best_EPE`` a 0-dim tensor. Such a file, written here the same way (the location rewritten in
    the stream, since this machine has no GPU), loads strictly on a CPU and gives the reference flow."""
    import collections
    import io

    sd = collections.OrderedDict(ref["regen"](ref["keys"]["FlowNet2C"]["keys"]))
    buf = io.BytesIO()
    torch.save({"arch": "FlowNet2C", "epoch": 57, "state_dict": sd, "best_EPE": torch.tensor(2.1)}, buf,
               _use_new_zipfile_serialization=False, pickle_protocol=2)
    raw = buf.getvalue()
    assert not raw.startswith(b"PK") and raw.count(b"X\x03\x00\x00\x00cpu") == 1  # legacy stream; the location, memoised once
    (tmp_path / "FlowNet2-C_checkpoint.pth.tar").write_bytes(raw.replace(b"X\x03\x00\x00\x00cpu", b"X\x06\x00\x00\x00cuda:0"))
    m = load_flownet2(tmp_path / "FlowNet2-C_checkpoint.pth.tar")
    assert isinstance(m, FlowNet2C)
    with torch.no_grad():
        flow = m(ref["input"])
    assert (flow - torch.load(ref["base"] / "regen" / "FlowNet2C_output.pt")["flow"]).abs().max() < 1e-4


def test_loader_names_missing_and_unexpected_keys(ref):
    sd = ref["regen"](ref["keys"]["FlowNet2CSS"]["keys"])
    del sd["flownets_2.predict_flow2.bias"]
    sd["flownets_2.extra.weight"] = torch.zeros(1)
    with pytest.raises(ValueError, match=r"missing 1 keys .*flownets_2.predict_flow2.bias.*unexpected 1 keys .*flownets_2.extra.weight"):
        load_flownet2(sd)
    with pytest.raises(ValueError, match="not a FlowNet2"):
        load_flownet2({"foo.weight": torch.zeros(1)})
    with pytest.raises(FileNotFoundError):
        load_flownet2("/nonexistent/flownet2.pth.tar")


def test_clvo_starts_from_flownet2css_weights(ref):
    """With CSS's weights, CL-VO's pair features are FlowNet2-CSS's last stage conv6_1."""
    model = build_model(model_config("clvo", "full", height=128, width=192)).eval()
    sd = ref["regen"](ref["keys"]["FlowNet2CSS"]["keys"])
    copied = copy_flownet2css_into_clvo(model, sd)
    assert "flownets_2.conv6_1.0.weight" in copied and not any("predict_flow" in k and k.startswith("flownets_2") for k in copied)
    # S2's decoder is not used: deconv5..2 (8 keys), predict_flow6..2 (10), upsampled_flow (4, weight only).
    assert len(copied) == 132 - 22
    css = regen_model(ref, "FlowNet2CSS")
    got = {}
    _capture(css.flownets_2.conv6_1, got, "c61")
    x = nvidia_normalize(ref["input"])
    with torch.no_grad():
        css(ref["input"])
        feats = model.pair_features(x)
    torch.testing.assert_close(feats, got["c61"][0].flatten(1), atol=1e-6, rtol=1e-5)


def test_clvo_cascade_starts_from_a_trained_clvo_checkpoint(tmp_path):
    """A trained CL-VO's cascade (as a ``clvo train`` or shipped checkpoint holds it, under
    ``model.``) is copied whole and only it: the pose head keeps its own start."""
    torch.manual_seed(0)
    trained, fresh = (build_model(model_config("clvo", "tiny")) for _ in range(2))
    path = tmp_path / "trained.ckpt"
    torch.save({"clvo": {"config": {}}, "state_dict": {f"model.{k}": v for k, v in trained.state_dict().items()}}, path)
    head = {k: v.clone() for k, v in fresh.state_dict().items() if not k.startswith(("flownetc", "flownets_1", "flownets_2"))}
    copied = copy_flownet2css_into_clvo(fresh, path)
    cascade = [k for k in trained.state_dict() if k.startswith(("flownetc", "flownets_1", "flownets_2"))]
    assert copied == sorted(cascade)
    for k in cascade:
        torch.testing.assert_close(fresh.state_dict()[k], trained.state_dict()[k], rtol=0, atol=0)
    for k, v in head.items():
        torch.testing.assert_close(fresh.state_dict()[k], v, rtol=0, atol=0)
    assert any(not torch.equal(v, trained.state_dict()[k]) for k, v in head.items())
    with pytest.raises(ValueError, match="FlowNet2-CSS checkpoint or a CL-VO checkpoint"):
        copy_flownet2css_into_clvo(fresh, {"conv_redir.0.weight": torch.zeros(1)})


@pytest.mark.parametrize("name", ["clvo", "deepvo"])
def test_tiny_models_gradients_reach_every_parameter(name):
    torch.manual_seed(0)
    m = build_model(model_config(name, "tiny"))
    poses = m(torch.randn(2, 4, 3, 64, 192))
    assert poses.shape == (2, 3, 6)
    poses.square().sum().backward()
    missing = [n for n, p in m.named_parameters() if p.grad is None or not torch.isfinite(p.grad).all() or p.grad.abs().sum() == 0]
    assert not missing, missing[:5]


def test_freezing_the_flow_networks():
    m = build_model(model_config("clvo", "tiny", freeze_flow=True))
    m(torch.randn(1, 3, 3, 64, 192)).sum().backward()
    assert all(p.grad is None for p in m.flownetc.parameters())
    assert all(p.grad is not None for p in m.regressor.parameters())


@pytest.mark.parametrize("name", ["clvo", "deepvo"])
def test_streaming_equals_batch(name):
    torch.manual_seed(1)
    m = build_model(model_config(name, "tiny")).eval()
    x = torch.randn(2, 6, 3, 64, 192)
    with torch.no_grad():
        batch = m(x)
    m.reset()
    assert m.step(x[:, 0]) is None
    stream = torch.stack([m.step(x[:, k]) for k in range(1, 6)], 1)
    torch.testing.assert_close(stream, batch, atol=1e-6, rtol=1e-5)


def test_full_size_models_construct_and_run_one_pair():
    torch.manual_seed(0)
    clvo = build_model(model_config("clvo", "full")).eval()
    assert isinstance(clvo, CLVO)
    assert sum(p.numel() for p in clvo.flownetc.parameters()) == NVIDIA_PARAMS["FlowNet2C"]
    n_lstm_in = clvo.regressor.lstm.input_size
    assert n_lstm_in == 1024 * 3 * 10 and clvo.regressor.lstm.hidden_size == 1000
    x = torch.randn(1, 2, 3, 192, 640) * 0.2
    with torch.no_grad():
        out = clvo(x)
    assert out.shape == (1, 1, 6) and torch.isfinite(out).all()
    del clvo
    deepvo = build_model(model_config("deepvo", "full")).eval()
    with torch.no_grad():
        assert deepvo(x).shape == (1, 1, 6)


def test_bad_input_is_explained():
    m = build_model(model_config("deepvo", "tiny"))
    with pytest.raises(ValueError, match=r"\(B, T\+1, 3, H, W\)"):
        m(torch.randn(2, 3, 64, 192))
    with pytest.raises(ValueError, match="the model takes 64x192"):
        m(torch.randn(1, 2, 3, 128, 384))
    with pytest.raises(ValueError, match="multiples of 64"):
        model_config("clvo", "full", height=184, width=608)


def test_gradient_checkpointing_keeps_the_gradients_and_saves_less():
    """``model.grad_checkpoint`` on a fine-tuned cascade: the same loss and gradients, with a
    fraction of the activations kept for backward."""
    from dataclasses import replace

    def saved_and_grads(checkpointing):
        torch.manual_seed(0)
        model = build_model(replace(model_config("clvo", "tiny"), grad_checkpoint=checkpointing, dropout=0.0))
        x = torch.randn(2, 3, 3, 64, 192, generator=torch.Generator().manual_seed(1)) * 0.3
        sizes = {}

        def pack(t):
            sizes[t.data_ptr()] = t.numel() * t.element_size()
            return t

        with torch.autograd.graph.saved_tensors_hooks(pack, lambda t: t):
            loss = model(x).square().sum()
        loss.backward()
        return sum(sizes.values()), loss.item(), {n: p.grad for n, p in model.named_parameters()}

    plain, loss, grads = saved_and_grads(False)
    lean, loss2, grads2 = saved_and_grads(True)
    assert loss2 == pytest.approx(loss, rel=1e-6)
    assert grads["flownetc.conv1.0.weight"].abs().sum() > 0  # the cascade is trained, not frozen
    for n in grads:
        torch.testing.assert_close(grads2[n], grads[n], rtol=1e-4, atol=1e-6)
    assert lean < 0.5 * plain, (lean, plain)
