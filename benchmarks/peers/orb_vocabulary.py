"""Build a DBoW2-format text vocabulary (as ORB-SLAM's ``ORBvoc.txt``) from ORB descriptors.

Hierarchical k-medians on binary descriptors: each node's descriptors are split into k clusters
by Hamming distance (k-means++ seeding, bitwise-majority centres), down to L levels; leaves get
an idf weight log(N images / images containing the word), kept above zero. The text layout is
what DBoW2's ``loadFromTextFile`` reads: a header ``k L scoring weighting`` (L1 norm, TF-IDF:
``0 0``), then one line per node in creation order, ``parent is_leaf d0 ... d31 weight``, and
no trailing newline (the loader would read it as an extra node).

Run: python benchmarks/peers/orb_vocabulary.py --images DIR [DIR ...] --out vocab.txt [--k 10 --levels 6]
"""

import argparse
from pathlib import Path

import cv2
import numpy as np

POPCOUNT = np.array([bin(i).count("1") for i in range(256)], np.uint8)


def hamming(a: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(n, 32) x (k, 32) uint8 -> (n, k) Hamming distances."""
    return POPCOUNT[a[:, None, :] ^ centres[None, :, :]].sum(-1, dtype=np.int32)


def majority(d: np.ndarray) -> np.ndarray:
    bits = np.unpackbits(d, axis=1)
    return np.packbits(bits.sum(0) * 2 > len(d))


def kmedians(d: np.ndarray, k: int, rng: np.random.Generator, iters: int = 8) -> list[np.ndarray]:
    """Indices of ``d`` in each of (up to) k clusters."""
    centres = [d[rng.integers(len(d))]]
    for _ in range(1, k):
        dist = hamming(d, np.stack(centres)).min(1).astype(np.float64)
        if dist.sum() == 0:
            break
        centres.append(d[rng.choice(len(d), p=dist**2 / (dist**2).sum())])
    centres = np.stack(centres)
    for _ in range(iters):
        assign = hamming(d, centres).argmin(1)
        new = np.stack([majority(d[assign == c]) if (assign == c).any() else centres[c] for c in range(len(centres))])
        if np.array_equal(new, centres):
            break
        centres = new
    assign = hamming(d, centres).argmin(1)
    return [np.flatnonzero(assign == c) for c in range(len(centres)) if (assign == c).any()]


def build(descriptors: list[np.ndarray], k: int = 10, levels: int = 6, seed: int = 0, max_per_node: int = 20000):
    """Nodes as (parent, is_leaf, descriptor, weight) in breadth-first creation order."""
    rng = np.random.default_rng(seed)
    image_of = np.concatenate([np.full(len(d), i) for i, d in enumerate(descriptors)])
    all_d = np.concatenate(descriptors)
    nodes = []  # (parent, is_leaf, descriptor, weight)
    queue = [(0, np.arange(len(all_d)), 0)]  # (node id, member indices, depth)
    while queue:
        nid, members, depth = queue.pop(0)
        d = all_d[members]
        if len(d) <= k:
            groups = [np.array([i]) for i in range(len(d))]
        else:
            sample = members if len(members) <= max_per_node else rng.choice(members, max_per_node, replace=False)
            centres_groups = kmedians(all_d[sample], k, rng)
            centres = np.stack([majority(all_d[sample][g]) for g in centres_groups])
            assign = hamming(d, centres).argmin(1)
            groups = [np.flatnonzero(assign == c) for c in range(len(centres)) if (assign == c).any()]
        for g in groups:
            idx = members[g]
            leaf = depth + 1 >= levels or len(idx) <= 1 or len(groups) == 1
            nodes.append([nid, leaf, majority(all_d[idx]), 0.0, idx])
            if not leaf:
                queue.append((len(nodes), idx, depth + 1))
    n_images = len(descriptors)
    for node in nodes:
        if node[1]:
            with_word = len(np.unique(image_of[node[4]]))
            node[3] = max(float(np.log(n_images / with_word)), 1e-6)
    return [(p, leaf, desc, w) for p, leaf, desc, w, _ in nodes]


def write(nodes, path: Path, k: int, levels: int) -> None:
    lines = [f"{k} {levels} 0 0"]
    for parent, leaf, desc, w in nodes:
        lines.append(f"{parent} {int(leaf)} " + " ".join(str(int(b)) for b in desc) + f" {w:.6f}")
    Path(path).write_text("\n".join(lines))


def orb_descriptors(files: list[Path], n: int = 1000) -> list[np.ndarray]:
    orb = cv2.ORB_create(nfeatures=n)
    out = []
    for f in files:
        img = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        _, d = orb.detectAndCompute(img, None)
        if d is not None and len(d):
            out.append(d)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", nargs="+", required=True, help="folders of training images")
    ap.add_argument("--out", required=True)
    ap.add_argument("--k", type=int, default=10)
    ap.add_argument("--levels", type=int, default=6)
    ap.add_argument("--every", type=int, default=2, help="use every n-th image")
    args = ap.parse_args()
    files = [f for d in args.images for f in sorted(Path(d).glob("*.png"))[:: args.every]]
    desc = orb_descriptors(files)
    nodes = build(desc, args.k, args.levels)
    write(nodes, args.out, args.k, args.levels)
    print(f"{len(nodes)} nodes, {sum(n[1] for n in nodes)} words from {sum(len(d) for d in desc)} descriptors of {len(desc)} images -> {args.out}")


if __name__ == "__main__":
    main()
