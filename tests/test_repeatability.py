"""The same seed gives the same rendered bytes, the same training curve, the same weights and the
same metrics."""

import csv
import hashlib
import json
import logging

import pytest
import torch

from clvo.cli.main import main
from clvo.synth import SynthConfig, generate_dataset

pytestmark = pytest.mark.xdist_group("repeatability")  # one worker builds the module's fixture, not both


def digest(folder) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.rglob("*")) if p.is_file()}


def curve(run) -> list[dict]:
    with open(run / "csv" / "metrics.csv", newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def twice(tmp_path_factory):
    d = tmp_path_factory.mktemp("repeat")
    cfg = SynthConfig(sequences=["00", "01"], frames=[30, 24], height=64, width=192, seed=21, stereo=True)
    for k in ("a", "b"):
        generate_dataset(d / f"data_{k}", cfg, progress=False)
    logging.raiseExceptions = False
    for k in ("a", "b"):
        ov = [f"data.root={d / 'data_a'}", 'data.train=["00"]', 'data.val=["01"]', "data.test=[]", f"data.cache_dir={d / f'cache_{k}'}",
              f"out={d / f'run_{k}'}", "data.per_sequence=3", "data.batch_size=2", "data.min_len=3", "data.max_len=5", "data.val_len=8",
              "curriculum.max_epochs=1", "accelerator=cpu", "devices=1", "progress=false", "seed=5", "data.augment.mirror=0.5"]
        assert main(["train", "--config", "configs/deepvo_demo.yaml", *ov]) == 0
    return d


def test_rendering_is_byte_identical(twice):
    a, b = digest(twice / "data_a"), digest(twice / "data_b")
    assert len(a) > 100 and a == b


def test_training_curve_and_weights_are_identical(twice):
    ca, cb = curve(twice / "run_a"), curve(twice / "run_b")
    assert len(ca) >= 3 and ca == cb
    a = torch.load(twice / "run_a" / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    b = torch.load(twice / "run_b" / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_metrics_are_identical(twice, tmp_path):
    for k in ("a", "b"):
        assert main(["eval", "--checkpoint", str(twice / f"run_{k}" / "checkpoints" / "last.ckpt"), "--data", str(twice / "data_a"), "--sequences",
                     "00", "01", "--out", str(tmp_path / k), "--cache-dir", str(tmp_path / "cache"), "--no-plots"]) == 0
    ma, mb = (json.loads((tmp_path / k / "metrics.json").read_text()) for k in ("a", "b"))
    assert ma == mb and ma["sequences"]["00"]["ate_rmse_m"] > 0
