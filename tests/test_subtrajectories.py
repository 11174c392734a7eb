"""Training samples (paper Sec. IV-D): sub-trajectory draws, their augmentation, the frame cache."""

import os

import numpy as np
import pytest
import torch

from clvo.geometry import pose_to_matrix
from clvo.recordings.frames import FrameSpec
from clvo.training.frame_cache import cached_frames
from clvo.training.sampling import EpochSampler
from clvo.training.subtrajectories import MIRROR, Augment, Normalizer, SequenceData, SubTrajectories, Windows, crop_collate, relative_targets


def random_poses(n, seed):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.05, (n, 3)), 0)).as_matrix()
    T[:, :3, 3] = np.cumsum(rng.normal(0, 1.0, (n, 3)), 0)
    return T


def sequence(name, n, seed):
    """Frame k holds the number k in every pixel, so a sample's frames name their indices."""
    frames = np.broadcast_to(np.arange(n, dtype=np.uint8)[:, None, None, None], (n, 4, 6, 3)).copy()
    frames[:, :, 0] = 255  # a marked left column shows mirroring
    poses = random_poses(n, seed)
    return SequenceData(name, frames, relative_targets(poses), poses)


def identity_normalizer():
    return Normalizer(np.zeros(3, np.float32))


def frame_ids(images):
    return (images[:, 0, 0, -1] * 255).round().long().tolist()


def test_each_epoch_draws_per_sequence_samples_within_bounds_and_repeats_by_seed():
    seqs = [sequence("a", 40, 0), sequence("b", 25, 1)]
    ds = SubTrajectories(seqs, identity_normalizer(), per_sequence=10, min_len=5, max_len=9, seed=3)
    ds.set_epoch(4)
    first = list(ds.samples)
    assert len(first) == 20 and sorted(s[0] for s in first) == [0] * 10 + [1] * 10
    for si, start, length, stride, back, mirror, window in first:
        assert 5 <= length <= window == 9 and start >= 0 and start + window <= len(seqs[si].targets)
        assert (stride, back, mirror) == (1, False, False)
    ds.set_epoch(5)
    assert ds.samples != first
    ds.set_epoch(4)
    assert ds.samples == first
    images, targets, length = ds[0]
    assert ds[(4, 0)][2] == length and torch.equal(ds[(5, 0)][1], ds[(5, 0)][1])  # (epoch, i) keys of an EpochSampler
    si, start, drawn, window = first[0][0], first[0][1], first[0][2], first[0][6]
    assert length == drawn
    assert frame_ids(images) == list(range(start, start + window + 1))
    assert torch.equal(targets, torch.from_numpy(seqs[si].targets[start : start + window]))


def test_strided_and_reversed_samples_carry_the_relative_poses_of_their_frames():
    seq = sequence("a", 60, 2)
    ds = SubTrajectories([seq], identity_normalizer(), per_sequence=200, min_len=4, max_len=6, seed=0, augment=Augment((1, 2, 3), reverse=0.5))
    assert {s[3] for s in ds.samples} == {1, 2, 3} and {s[4] for s in ds.samples} == {False, True}
    M = pose_to_matrix(torch.from_numpy(seq.targets.astype(np.float64)))
    checked = 0
    for i, (_, start, _, stride, back, _, window) in enumerate(ds.samples[:40]):
        images, targets, _ = ds[i]
        ids = frame_ids(images)
        assert len(ids) == window + 1 and all(abs(b - a) == stride for a, b in zip(ids, ids[1:]))
        assert ids[0] == (start + window * stride if back else start)
        # The target from frame a to frame b, composed independently from the consecutive ones.
        for j, (a, b) in enumerate(zip(ids, ids[1:])):
            lo, hi = min(a, b), max(a, b)
            T = torch.eye(4, dtype=torch.float64)
            for k in range(lo, hi):
                T = T @ M[k]
            if a > b:
                T = torch.linalg.inv(T)
            np.testing.assert_allclose(pose_to_matrix(targets[j].double()).numpy(), T.numpy(), atol=2e-5)
            checked += 1
    assert checked > 100


def test_mirroring_flips_the_images_and_matches_mirrored_world_poses():
    seq = sequence("a", 30, 4)
    # Mirroring the world in x (M T M for every pose) must give the sign pattern MIRROR.
    Mx = np.diag([-1.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(relative_targets(Mx @ seq.poses @ Mx), seq.targets * MIRROR, atol=1e-5)
    ds = SubTrajectories([seq], identity_normalizer(), per_sequence=20, min_len=4, max_len=4, seed=0, augment=Augment(mirror=1.0))
    images, targets, _ = ds[0]
    _, start, length, *_ = ds.samples[0]
    assert (images[:, :, :, -1] > 0.99).all() and (images[:, :, :, 0] < 0.99).all()  # the marked column moved right
    assert torch.equal(targets, torch.from_numpy(seq.targets[start : start + length] * MIRROR))


def test_bad_strides_and_too_short_sequences():
    with pytest.raises(ValueError, match="strides must be positive"):
        SubTrajectories([sequence("a", 30, 0)], identity_normalizer(), augment=Augment((0, 1)))
    with pytest.raises(ValueError, match=r"no training sequence has the 6 frames \(5 relative poses\)"):
        SubTrajectories([sequence("a", 5, 0)], identity_normalizer(), min_len=5)
    # A stride that leaves fewer than min_len poses falls back to the longest that fits.
    ds = SubTrajectories([sequence("a", 13, 0)], identity_normalizer(), per_sequence=30, min_len=4, max_len=4, augment=Augment((5,)))
    assert {s[3] for s in ds.samples} == {3}


def test_frame_cache_is_built_once_and_rebuilt_when_an_image_changes(tmp_path):
    import cv2

    files = []
    for k in range(3):
        f = tmp_path / f"{k:06d}.png"
        cv2.imwrite(str(f), np.full((20, 30, 3), 40 * k, np.uint8))
        files.append(f)
    a = cached_frames(files, FrameSpec(8, 12), tmp_path / "cache", "s", progress=False)
    assert a.shape == (3, 8, 12, 3) and [int(a[k].mean()) for k in range(3)] == [0, 40, 80]
    assert len(list((tmp_path / "cache").iterdir())) == 1
    cached_frames(files, FrameSpec(8, 12), tmp_path / "cache", "s", progress=False)
    assert len(list((tmp_path / "cache").iterdir())) == 1
    before = files[1].stat().st_mtime_ns
    cv2.imwrite(str(files[1]), np.full((20, 30, 3), 200, np.uint8))
    os.utime(files[1], ns=(before + 10**9, before + 10**9))  # a coarse file-system clock must not hide the change
    b = cached_frames(files, FrameSpec(8, 12), tmp_path / "cache", "s", progress=False)
    assert int(b[1].mean()) == 200 and len(list((tmp_path / "cache").iterdir())) == 2


def test_batches_train_every_configured_length_not_mostly_the_shortest():
    """Lengths 5-10 in batches of 4: cropping each batch to its shortest member trained about
    half the batches at 5 poses and almost none at 10; one drawn length per batch trains each
    length about equally often."""
    from torch.utils.data import DataLoader

    ds = SubTrajectories([sequence("a", 200, 0), sequence("b", 200, 1)], identity_normalizer(), per_sequence=400, min_len=5, max_len=10, seed=1)
    lengths = []
    for epoch in range(2):
        sampler = EpochSampler(len(ds))
        sampler.set_epoch(epoch)
        lengths += [t.shape[1] for _, t in DataLoader(ds, batch_size=4, sampler=sampler, collate_fn=crop_collate)]
    counts = np.bincount(lengths, minlength=11)[5:]
    share = counts / counts.sum()
    assert share.min() > 0.12 and share.max() < 0.22, share  # uniform: 1/6 each
    images, targets = next(iter(DataLoader(Windows([sequence("v", 50, 2)], identity_normalizer(), 10), batch_size=3, collate_fn=crop_collate)))
    assert images.shape[:2] == (3, 11) and targets.shape[:2] == (3, 10)


def test_epoch_sampler_splits_ranks_and_carries_the_epoch(monkeypatch):
    import clvo.training.sampling as sampling

    s = EpochSampler(7)
    s.set_epoch(3)
    monkeypatch.setattr(sampling, "rank_and_world", lambda: (1, 2))
    assert list(s) == [(3, 1), (3, 3), (3, 5), (3, 0)]
    monkeypatch.setattr(sampling, "rank_and_world", lambda: (0, 2))
    assert list(s) == [(3, 0), (3, 2), (3, 4), (3, 6)]
