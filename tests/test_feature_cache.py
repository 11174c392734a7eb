"""The frozen cascade's features kept per distinct pair while CL-VO trains (models/feature_cache.py)."""

import pytest
import torch

from clvo.models import build_model, model_config
from clvo.models.feature_cache import PairFeatureCache, check_cacheable


@pytest.fixture(scope="module")
def frozen():
    torch.manual_seed(0)
    return build_model(model_config("clvo", "tiny", freeze_flow=True)).eval()


def pairs_of(images):
    return torch.cat([images[:, :-1], images[:, 1:]], 2).flatten(0, 1)


class Counted:
    """The cascade's pair features, counting the pairs it is run on (padding included)."""

    def __init__(self, model):
        self.model, self.rows = model, 0

    def __call__(self, pairs):
        self.rows += len(pairs)
        return self.model.pair_features(pairs)


def test_cached_features_equal_the_cascades_and_each_pair_is_computed_once(frozen):
    images = torch.randn(2, 4, 3, 64, 192)
    with torch.no_grad():
        plain = frozen(images)
        frozen.feature_cache = cache = PairFeatureCache(64)
        try:
            first, again = frozen(images), frozen(images)
        finally:
            frozen.feature_cache = None
    torch.testing.assert_close(first, plain, atol=1e-5, rtol=1e-5)
    assert torch.equal(first, again)
    assert (cache.misses, cache.hits, len(cache)) == (6, 6, 6)


def test_a_pair_is_the_same_whatever_batch_it_was_first_met_in(frozen):
    """New pairs are computed in chunks of one size: a run resumed with an empty cache, meeting the
    pairs in other batches, gets the same features to the bit."""
    f = torch.randn(5, 3, 64, 192)
    with torch.no_grad():
        a = PairFeatureCache(64)(frozen.pair_features, f[None, 0:4])  # pairs 01 12 23
        b = PairFeatureCache(64)(frozen.pair_features, torch.stack([f[2:5], f[[0, 1, 0]]]))  # 23 34 01 10
    assert torch.equal(a[2], b[0]) and torch.equal(a[0], b[2])
    assert not torch.equal(b[2], b[3])  # a pair's frames in the other order are another pair


def test_prefilled_pairs_are_the_ones_a_step_computes_and_fill_whole_chunks(frozen):
    """An epoch's pairs met before its steps: every step then hits, with the features it would have
    computed itself, and the cascade runs on whole chunks but the last, where a step meeting 1-4 new
    pairs ran a chunk of 16 for them."""
    torch.manual_seed(1)
    f = torch.randn(12, 3, 64, 192)
    steps = [f[None, 0:3], f[None, 1:5], f[None, 4:7], torch.stack([f[6:9], f[8:11]]), f[None, 10:12]]  # 11 distinct pairs
    with torch.no_grad():
        plain, cascade = PairFeatureCache(64), Counted(frozen)
        want = [plain(cascade, s) for s in steps]
        assert cascade.rows == 16 * len(steps)
        ahead, cascade = PairFeatureCache(64), Counted(frozen)
        assert ahead.prefill(cascade, steps) == 11 and cascade.rows == 16
        got = [ahead(cascade, s) for s in steps]
    assert cascade.rows == 16 and ahead.misses == 0
    for w, g in zip(want, got):
        assert torch.equal(w, g)


def test_a_changed_pixel_is_a_new_pair_and_the_cap_holds(frozen):
    images = torch.randn(1, 3, 3, 64, 192)
    changed = images.clone()
    changed[0, 2, 0, 10, 10] += 1e-3  # the last frame: the second pair changes, the first does not
    with torch.no_grad():
        cache = PairFeatureCache(64)
        cache(frozen.pair_features, images)
        out = cache(frozen.pair_features, changed)
        assert (cache.hits, cache.misses) == (1, 3)
        torch.testing.assert_close(out[1], frozen.pair_features(pairs_of(changed)[1:2])[0], atol=1e-4, rtol=1e-4)
        tiny = PairFeatureCache(0.001)  # 1 kB: less than one tiny CL-VO feature (3 kB)
        torch.testing.assert_close(tiny(frozen.pair_features, images), frozen.pair_features(pairs_of(images)), atol=1e-4, rtol=1e-4)
        assert tiny.prefill(frozen.pair_features, [images]) == 2  # computed, and not kept
    assert len(tiny) == 0 and tiny.bytes == 0 and tiny.refused


def test_only_a_frozen_cascade_or_encoder_is_cached(tmp_path):
    from clvo.training.config import load_config
    from clvo.training.module import VOModule

    on = VOModule(load_config(None, ["model.name=clvo", "model.size=tiny", "model.freeze_flow=true", f"out={tmp_path}"]))
    off = VOModule(load_config(None, ["model.name=clvo", "model.size=tiny", "model.freeze_flow=false", f"out={tmp_path}"]))
    none = VOModule(load_config(None, ["model.name=clvo", "model.size=tiny", "model.freeze_flow=true", "frozen_cache_mb=0", f"out={tmp_path}"]))
    assert isinstance(on.model.feature_cache, PairFeatureCache)
    assert off.model.feature_cache is None and none.model.feature_cache is None
    with pytest.raises(ValueError, match="trainable"):
        check_cacheable(off.model.flow_modules())
    assert "feature_cache" not in "".join(on.model.state_dict())
    deepvo = VOModule(load_config(None, ["model.name=deepvo", "model.size=tiny", "model.freeze_flow=true", f"out={tmp_path}"]))
    assert isinstance(deepvo.model.feature_cache, PairFeatureCache)  # a frozen DeepVO encoder is as fixed a function


def test_training_with_the_epochs_pairs_prefilled_is_the_same_to_the_bit_with_less_cascade_work(tmp_path, monkeypatch):
    """Frozen tiny CL-VO, six epochs (three stages of two) of augmented sub-trajectories, the stage
    switches restoring the stage's best weights: prefilling each epoch's pairs
    (VOModule.prefill_features) leaves the trained weights equal to the bit and runs the cascade
    on fewer pairs than computing each step's new pairs in padded chunks."""
    from clvo.cli.main import main
    from clvo.synth import SynthConfig, generate_dataset
    from clvo.training.module import VOModule

    generate_dataset(tmp_path / "root", SynthConfig(sequences=["00", "01"], frames=[40, 20], height=64, width=192, seed=4), progress=False)
    rows = {"n": 0}
    compute = PairFeatureCache._compute

    def counted(self, fn, pairs):
        rows["n"] += self.chunk
        return compute(self, fn, pairs)

    monkeypatch.setattr(PairFeatureCache, "_compute", counted)

    def train(out):
        rows["n"] = 0
        assert main(["train", "model.name=clvo", "model.size=tiny", "model.freeze_flow=true", f"data.root={tmp_path / 'root'}", "data.train=[00]",
                     "data.val=[01]", "data.test=[]", "data.per_sequence=12", "data.batch_size=4", "data.min_len=3", "data.max_len=6",
                     "data.val_len=10", "data.augment.strides=[1,2]", "data.augment.mirror=0.5", f"data.cache_dir={tmp_path / 'cache'}",
                     "curriculum.max_epochs=2", f"out={out}", "progress=false", "accelerator=cpu",
                     "devices=1", "seed=2"]) == 0
        return rows["n"], torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]

    prefilled, a = train(tmp_path / "prefilled")
    monkeypatch.setattr(VOModule, "prefill_features", lambda self, loader: None)
    stepwise, b = train(tmp_path / "stepwise")
    assert prefilled < stepwise, (prefilled, stepwise)
    for k, v in a.items():
        assert torch.equal(v, b[k]), k
