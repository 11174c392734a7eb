"""``clvo export`` and ONNX Runtime inference: the exported step graph gives PyTorch's poses to
1e-4 over a stream (the LSTM state carried between calls by the caller), ``clvo infer`` writes the
same trajectory with either runtime, and foreign or broken files are clear errors."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from clvo.cli.main import main
from clvo.io import read_kitti_poses
from clvo.synth import SynthConfig, generate_dataset

pytestmark = pytest.mark.xdist_group("onnx")  # one worker builds the module's fixture, not both

pytest.importorskip("onnxruntime", reason="the onnx extra is not installed (pip install -e '.[onnx]')")

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "weights" / "clvo_tiny_synth.ckpt"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The shipped tiny CL-VO (FlowNet2 correlation and warping, two LSTM layers) exported by the
    command, which itself runs both runtimes on three frames, and a 12-frame rendered clip."""
    d = tmp_path_factory.mktemp("onnx")
    assert main(["export", "--checkpoint", str(SHIPPED), "--onnx", str(d / "m.onnx")]) == 0
    generate_dataset(d / "root", SynthConfig(sequences=["00"], frames=12, height=64, width=192, seed=3), progress=False)
    return d


@pytest.mark.slow(40)
def test_onnx_stream_equals_pytorch_stream(exported):
    from clvo.inference import load_onnx
    from clvo.training.checkpoint import load_trained

    model, norm, cfg = load_trained(SHIPPED, "cpu")
    vo, meta = load_onnx(exported / "m.onnx")
    assert meta == {"config": cfg, "normalizer": norm.state()}
    g = torch.Generator().manual_seed(1)
    frames = [torch.rand(1, 3, 64, 192, generator=g) - 0.5 for _ in range(6)]
    model.reset()
    ours, theirs = [model.step(f) for f in frames], [vo.step(f) for f in frames]
    assert ours[0] is None and theirs[0] is None
    ours, theirs = torch.cat(ours[1:]), torch.cat(theirs[1:])
    assert ours.abs().max() > 1e-3  # the poses are not all zero: the comparison means something
    torch.testing.assert_close(theirs, ours, atol=1e-4, rtol=0)
    vo.reset()  # a reset forgets the state: frames 3 -> 4 as a first pair, not as the stream's fourth
    vo.step(frames[3])
    again = vo.step(frames[4])
    model.reset()
    model.step(frames[3])
    torch.testing.assert_close(again, model.step(frames[4]), atol=1e-4, rtol=0)
    assert (again - theirs[3]).abs().max() > 1e-4  # the carried state mattered


@pytest.mark.slow(80)
def test_infer_and_eval_with_onnx_runtime_write_pytorchs_trajectory(exported, tmp_path):
    images = exported / "root" / "sequences" / "00" / "image_2"
    runs = {"torch": ["--checkpoint", str(SHIPPED)], "onnx file": ["--checkpoint", str(exported / "m.onnx")]}
    poses = {}
    for name, args in runs.items():
        out = tmp_path / f"{name}.txt"
        assert main(["infer", *args, "--images", str(images), "--out", str(out), "--no-progress"]) == 0
        poses[name] = read_kitti_poses(out).poses
    assert len(poses["torch"]) == 12 and np.abs(poses["torch"][-1, :3, 3]).max() > 1e-3
    np.testing.assert_allclose(poses["onnx file"], poses["torch"], atol=1e-4, rtol=0)
    for runtime in ("torch", "onnx"):  # clvo eval: chunks on PyTorch; exported on the fly (onnx_of, as infer --runtime onnx) and streamed
        assert main(["eval", "--checkpoint", str(SHIPPED), "--data", str(exported / "root"), "--sequences", "00", "--out", str(tmp_path / runtime),
                     "--runtime", runtime, "--cache-dir", str(tmp_path / "cache"), "--no-plots", "--no-progress"]) == 0
        np.testing.assert_allclose(read_kitti_poses(tmp_path / runtime / "00.txt").poses, poses["torch"], atol=1e-4, rtol=0)


@pytest.mark.slow(20)
def test_foreign_and_broken_onnx_files_are_clear_errors(exported, tmp_path, capsys):
    import onnx

    images = exported / "root" / "sequences" / "00" / "image_2"
    (tmp_path / "junk.onnx").write_bytes(b"not a model")
    h = onnx.helper
    x, y = (h.make_tensor_value_info(n, onnx.TensorProto.FLOAT, [1, 3]) for n in "xy")
    # IR version and opset set: onnx's defaults move ahead of what ONNX Runtime loads (onnx 1.24 with onnxruntime 1.32)
    graph = h.make_graph([h.make_node("Identity", ["x"], ["y"])], "identity", [x], [y])
    onnx.save(h.make_model(graph, ir_version=8, opset_imports=[h.make_opsetid("", 13)]), tmp_path / "identity.onnx")
    onnx.checker.check_model(onnx.load(tmp_path / "identity.onnx"))  # a valid ONNX model, just not clvo's
    for name, says in [("junk.onnx", "is not an ONNX model"), ("identity.onnx", "not a clvo step graph")]:
        code = main(["infer", "--checkpoint", str(tmp_path / name), "--images", str(images), "--out", str(tmp_path / "t.txt")])
        err = capsys.readouterr().err
        assert code == 2 and str(tmp_path / name) in err and says in err, err
    code = main(["infer", "--checkpoint", str(exported / "m.onnx"), "--device", "cuda", "--images", str(images), "--out", str(tmp_path / "t.txt")])
    assert code == 2 and "runs on the CPU" in capsys.readouterr().err
    code = main(["export", "--checkpoint", str(SHIPPED), "--onnx", str(exported / "m.onnx")])
    assert code == 2 and "pass --overwrite" in capsys.readouterr().err


def test_missing_onnx_extra_says_how_to_install(monkeypatch, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import onnxruntime now raises ImportError
    (tmp_path / "m.onnx").write_bytes(b"x")
    code = main(["infer", "--checkpoint", str(tmp_path / "m.onnx"), "--images", str(tmp_path), "--out", str(tmp_path / "t.txt")])
    err = capsys.readouterr().err
    assert code == 2 and "pip install -e '.[onnx]'" in err, err


@pytest.mark.slow(40)
def test_reproduce_predicts_on_onnx_runtime_as_on_pytorch(exported, tmp_path, capsys):
    """``clvo reproduce --runtime onnx``: a checkpoint row's test trajectory equals the PyTorch run's
    to 1e-4, done.json and results.json say which runtime made it, and the cluster commands carry it."""
    plan = tmp_path / "plan.yaml"
    plan.write_text(f"""name: onnx-tiny
data: {{root: {exported / "root"}, test: ["00"]}}
table: path
seeds: [0]
methods:
  - {{name: shipped, kind: checkpoint, checkpoint: {SHIPPED}}}
""")
    poses = {}
    for runtime in ("torch", "onnx"):
        out = tmp_path / runtime
        assert main(["reproduce", "--plan", str(plan), "--out", str(out), "--runtime", runtime, "--no-progress"]) == 0
        done = json.loads((out / "runs" / "shipped" / "seed0" / "done.json").read_text())
        results = json.loads((out / "results.json").read_text())
        assert done["runtime"] == runtime and results["methods"]["shipped"]["seeds"]["0"]["runtime"] == runtime
        poses[runtime] = read_kitti_poses(out / "runs" / "shipped" / "seed0" / "test" / "00.txt").poses
    assert len(poses["torch"]) == 12
    np.testing.assert_allclose(poses["onnx"], poses["torch"], atol=1e-4, rtol=0)
    capsys.readouterr()
    assert main(["reproduce", "--plan", str(plan), "--out", str(tmp_path / "c"), "--runtime", "onnx", "--print-commands"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines and all("--runtime onnx" in line for line in lines)
