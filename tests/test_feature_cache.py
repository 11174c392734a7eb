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
    """Each new pair is computed alone: a run resumed with an empty cache, meeting the pairs in other
    batches, gets the same features to the bit."""
    p = pairs_of(torch.randn(1, 6, 3, 64, 192))
    with torch.no_grad():
        a = PairFeatureCache(64)(frozen.pair_features, p[[0, 1, 2]])
        b = PairFeatureCache(64)(frozen.pair_features, p[[2, 4, 0, 0]])
    assert torch.equal(a[0], b[2]) and torch.equal(a[0], b[3]) and torch.equal(a[2], b[0])


def test_a_changed_pixel_is_a_new_pair_and_the_cap_holds(frozen):
    p = pairs_of(torch.randn(1, 3, 3, 64, 192))
    q = p.clone()
    q[1, 0, 10, 10] += 1e-3
    with torch.no_grad():
        cache = PairFeatureCache(64)
        cache(frozen.pair_features, p)
        out = cache(frozen.pair_features, q)
        assert (cache.hits, cache.misses) == (1, 3)
        torch.testing.assert_close(out[1], frozen.pair_features(q[1:2])[0], atol=1e-4, rtol=1e-4)
        tiny = PairFeatureCache(0.001)  # 1 kB: less than one tiny CL-VO feature (3 kB)
        torch.testing.assert_close(tiny(frozen.pair_features, p), frozen.pair_features(p), atol=1e-4, rtol=1e-4)  # batched: rounding apart
    assert len(tiny) == 0 and tiny.bytes == 0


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
