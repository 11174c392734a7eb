"""How rendered frames differ from real ones at the models' input size: intensity and gradient
histograms and radially averaged power spectra of grey 64x192 frames (tiny models' input), for
the shared real KITTI clips and for renders (the demo streets, the randomized look's twelve
streets, and a replay of KITTI 06's first poses at KITTI's aspect). Writes one figure and prints a table of summary numbers.

Run: .venv/bin/python benchmarks/appearance_gap.py [--out docs/figures/appearance_gap.png]
"""

import argparse
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"
SIZE = (64, 192)

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402


def grey_frames(folder: Path, every: int = 1) -> np.ndarray:
    """(N, H, W) float32 in [0, 1], resized as the training cache resizes (INTER_AREA)."""
    paths = sorted(folder.glob("*.png"))[::every]
    out = []
    for p in paths:
        img = cv2.imread(str(p), cv2.IMREAD_GRAYSCALE)
        out.append(cv2.resize(img, SIZE[::-1], interpolation=cv2.INTER_AREA).astype(np.float32) / 255.0)
    return np.stack(out)


def statistics(frames: np.ndarray) -> dict:
    gx = np.diff(frames, axis=2)[:, :-1, :]
    gy = np.diff(frames, axis=1)[:, :, :-1]
    grad = np.sqrt(gx**2 + gy**2)
    f = np.fft.fftshift(np.abs(np.fft.fft2(frames - frames.mean(axis=(1, 2), keepdims=True))) ** 2, axes=(1, 2)).mean(0)
    h, w = f.shape
    yy, xx = np.mgrid[:h, :w]
    r = np.sqrt(((yy - h // 2) / h) ** 2 + ((xx - w // 2) / w) ** 2)
    bins = np.linspace(0, 0.5, 33)
    idx = np.digitize(r.ravel(), bins)
    spectrum = np.array([f.ravel()[idx == i].mean() if (idx == i).any() else np.nan for i in range(1, len(bins))])
    lo, hi = slice(2, 8), slice(20, 32)
    return {"intensity": frames.ravel(), "grad": grad.ravel(), "freq": 0.5 * (bins[1:] + bins[:-1]), "spectrum": spectrum,
            "mean": float(frames.mean()), "std": float(frames.std()), "grad_median": float(np.median(grad)),
            "grad_p90": float(np.percentile(grad, 90)), "hf_share": float(np.nansum(spectrum[hi]) / np.nansum(spectrum[lo]))}


def sources(tmp: Path) -> list[tuple[str, np.ndarray]]:
    from clvo.cli.main import main

    out = []
    for n, what in (("06", "town"), ("01", "highway")):
        folder = SHARED / "kitti_mini" / "sequences" / n / "image_0"
        if folder.is_dir():
            out.append((f"real KITTI {n} ({what})", grey_frames(folder)))
    if not out:
        print(f"{SHARED / 'kitti_mini'} is absent: no real frames to compare with")
    assert main(["synth", "--preset", "demo", "--sequences", "00", "--frames", "51", "--out", str(tmp / "demo"), "--no-progress"]) == 0
    out.append(("rendered demo street", grey_frames(tmp / "demo" / "sequences" / "00" / "image_2")))
    assert main(["synth", "--preset", "randomized", "--frames", "20", "--out", str(tmp / "rand"), "--workers", "2", "--no-progress"]) == 0
    rand = [grey_frames(d / "image_2")[10:] for d in sorted((tmp / "rand" / "sequences").iterdir())]
    out.append(("rendered randomized streets", np.concatenate(rand)))
    poses = SHARED / "kitti_poses" / "06.txt"
    if poses.exists():
        assert main(["synth", "--preset", "kitti-like", "--sequences", "06", "--frames", "51", "--size", "192x640", "--motion", f"replay:{poses}",
                     "--out", str(tmp / "replay"), "--no-progress"]) == 0
        out.append(("rendered replay of KITTI 06", grey_frames(tmp / "replay" / "sequences" / "06" / "image_2")))
    return out


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "appearance_gap.png"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        stats = [(name, statistics(f)) for name, f in sources(Path(tmp))]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    for name, s in stats:
        style = "-" if name.startswith("real") else "--"
        ax[0].hist(s["intensity"], bins=64, range=(0, 1), density=True, histtype="step", linestyle=style, label=name)
        ax[1].hist(s["grad"], bins=64, range=(0, 0.3), density=True, histtype="step", linestyle=style, label=name)
        ax[2].loglog(s["freq"], s["spectrum"], style, label=name)
    ax[0].set(title="intensity (grey, 64x192)", xlabel="intensity", ylabel="density")
    ax[1].set(title="gradient magnitude", xlabel="|grad| per pixel", yscale="log")
    ax[2].set(title="radially averaged power spectrum", xlabel="cycles per pixel", ylabel="power")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print_table("Real and rendered frames at 64x192 (grey)", ["frames", "mean", "std", "median |grad|", "p90 |grad|", "power 0.31-0.5 / 0.03-0.125 cyc/px"],
                [[n, f"{s['mean']:.3f}", f"{s['std']:.3f}", f"{s['grad_median']:.4f}", f"{s['grad_p90']:.4f}", f"{s['hf_share']:.2e}"] for n, s in stats])
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
