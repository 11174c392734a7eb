"""Training throughput of tiny CL-VO and DeepVO on this CPU (samples/s and frames/s through the
model with backward and an Adam step), the data pipeline with and without the frame cache, and
peak memory. Uses a small `clvo synth` data set rendered in the run.

Run: .venv/bin/python benchmarks/bench_train.py
"""

import resource
import sys
import tempfile
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import matmul_peak_gflops, print_table  # noqa: E402

from clvo.losses import bounded_pose_loss  # noqa: E402
from clvo.models import build_model, model_config  # noqa: E402
from clvo.recordings.frames import FrameSpec, load_frame  # noqa: E402
from clvo.recordings.readers.kitti import find_sequence  # noqa: E402
from clvo.synth import SynthConfig, generate_dataset  # noqa: E402
from clvo.training.data import fit_normalizer, load_sequences  # noqa: E402
from clvo.training.subtrajectories import Augment, SubTrajectories, crop_collate  # noqa: E402


def main():
    print(f"float32 matmul peak: {matmul_peak_gflops():.0f} GFLOP/s, {torch.get_num_threads()} threads")
    tmp = Path(tempfile.mkdtemp())
    generate_dataset(tmp / "root", SynthConfig(sequences=["00", "01"], frames=200, height=128, width=384), progress=False)
    H, W = 64, 192
    t0 = time.perf_counter()
    seqs = load_sequences(str(tmp / "root"), ["00", "01"], FrameSpec(H, W), "auto", str(tmp / "cache"), progress=False)
    t_build = time.perf_counter() - t0
    norm = fit_normalizer(seqs, False)
    ds = SubTrajectories(seqs, norm, per_sequence=40, min_len=5, max_len=10, seed=0)

    rows = []
    t0 = time.perf_counter()
    frames = 0
    for i in range(len(ds)):
        x = ds[i][0]
        frames += x.shape[0]
    t_cached = time.perf_counter() - t0
    aug = SubTrajectories(seqs, norm, per_sequence=40, min_len=5, max_len=10, seed=0, augment=Augment((1, 2), mirror=0.5))
    t0 = time.perf_counter()
    aug_frames = sum(aug[i][0].shape[0] for i in range(len(aug)))
    t_aug = time.perf_counter() - t0
    files = find_sequence(tmp / "root", "00").images
    t0 = time.perf_counter()
    for f in files:
        load_frame(f, FrameSpec(H, W))
    t_decode = (time.perf_counter() - t0) / len(files)
    rows.append(["from the memory-mapped cache (normalised tensors)", f"{frames / t_cached:.0f}", "1.0"])
    rows.append(["from the cache with strides 1-2 and mirroring (deepvo_demo.yaml)", f"{aug_frames / t_aug:.0f}",
                 f"{(frames / t_cached) / (aug_frames / t_aug):.1f}"])
    rows.append(["decoding and resizing PNGs (what the cache saves)", f"{1 / t_decode:.0f}", f"{(frames / t_cached) * t_decode:.1f}"])
    rows.append(["building the cache once (400 frames)", f"{400 / t_build:.0f}", "-"])
    print_table("Data pipeline, frames/s (128x384 PNGs to 64x192 model input)", ["path", "frames/s", "x slower than cache"], rows)

    train_rows = []
    for name in ("deepvo", "clvo"):
        torch.manual_seed(0)
        model = build_model(model_config(name, "tiny"))
        opt = torch.optim.Adam(model.parameters(), lr=1e-3)
        batches = [crop_collate([ds[j] for j in range(k * 4, k * 4 + 4)]) for k in range(6)]
        for x, y in batches[:1]:
            bounded_pose_loss(model(x), y, 0.5, 2).backward()
        t0 = time.perf_counter()
        n_samples = n_frames = 0
        for x, y in batches[1:]:
            opt.zero_grad()
            bounded_pose_loss(model(x), y, 0.5, 2).backward()
            opt.step()
            n_samples += x.shape[0]
            n_frames += x.shape[0] * x.shape[1]
        dt = time.perf_counter() - t0
        train_rows.append([f"{name} tiny 64x192", f"{n_samples / dt:.1f}", f"{n_frames / dt:.0f}"])
    print_table("Training step (forward, backward, Adam), batches of 4 sub-trajectories of 5-10 poses", ["model", "samples/s", "frames/s"], train_rows)
    print_table(f"Frozen-prior tiny CL-VO (the demo and real plans' rows), seconds an epoch of {len(ds)} augmented sub-trajectories, "
                "the cascade's features cached once per distinct pair (frozen_cache_mb) or computed every step",
                ["epoch", "computed every step", "cached", "cached, prefilled", "ratio cached", "ratio prefilled", "pairs kept"],
                frozen_epochs(seqs, norm, len(ds)))
    print(f"\npeak resident memory of this process: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


def frozen_epochs(seqs, norm, n: int, epochs: int = 4) -> list[list[str]]:
    """Seconds per epoch of frozen CL-VO training, each epoch other sub-trajectories of the same frames
    (strides 1-2, mirrored half the time, as the demo config): without the feature cache, with it,
    and with it prefilled with the epoch's pairs before the steps (as training does), the prefill
    counted in the epoch."""
    from clvo.models.feature_cache import PairFeatureCache

    times, modes = {}, ("every step", "cached", "prefilled")
    for mode in modes:
        torch.manual_seed(0)
        model = build_model(model_config("clvo", "tiny", freeze_flow=True))
        model.feature_cache = None if mode == "every step" else PairFeatureCache(2048)
        opt = torch.optim.Adam([q for q in model.parameters() if q.requires_grad], lr=1e-3)
        for e in range(epochs):
            ds = SubTrajectories(seqs, norm, per_sequence=n // len(seqs), min_len=5, max_len=10, seed=e, augment=Augment((1, 2), mirror=0.5))
            t0 = time.perf_counter()
            batches = [crop_collate([ds[j] for j in range(k, k + 8)]) for k in range(0, len(ds) - 7, 8)]
            if mode == "prefilled":
                with torch.no_grad():
                    model.feature_cache.prefill(model.pair_features, (x for x, _ in batches))
            for x, y in batches:
                opt.zero_grad()
                bounded_pose_loss(model(x), y, 0.5, 2).backward()
                opt.step()
            times[mode, e] = time.perf_counter() - t0, len(model.feature_cache) if model.feature_cache is not None else 0
    return [[str(e + 1), *(f"{times[m, e][0]:.1f}" for m in modes), f"{times[modes[0], e][0] / times[modes[1], e][0]:.2f}",
             f"{times[modes[0], e][0] / times[modes[2], e][0]:.2f}", str(times[modes[2], e][1])] for e in range(epochs)]


if __name__ == "__main__":
    main()
