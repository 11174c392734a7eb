"""Memory of flow pretraining's pairs with 1x and 4x as many pairs: the pairs are written into
their cache as memory maps and read from there (two sets are read side by side, not concatenated),
against the same pairs held in memory as the loader did before (the baseline). Each measurement
runs in a fresh process: building the cache, then one pass over every pair through the training
dataset. RssAnon is the process's own memory (what grows with the pairs if they are held);
VmHWM also counts the page cache of the mapped files, which the kernel may drop.

Run: .venv/bin/python benchmarks/bench_flow_memory.py [--pairs 200]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import print_table  # noqa: E402

CHILD = r"""
import json, sys, numpy as np
from clvo.training.flow_pairs import FlowPairs, FlowPairSet, concat_pairs, load_flow_pairs
root, cache, mode = sys.argv[1], sys.argv[2], sys.argv[3]
names = sorted(p.name for p in __import__("pathlib").Path(root, "sequences").iterdir())
half = len(names) // 2
sets = [load_flow_pairs(root, part, 64, 192, cache, progress=False) for part in (names[:half], names[half:])]
if mode == "in-memory":  # the loader before: every array read into memory and the sets concatenated
    sets = [FlowPairSet(np.array(s.images), np.array(s.flow), np.array(s.valid), s.index) for s in sets]
    pairs = FlowPairSet(np.concatenate([s.images for s in sets]), np.concatenate([s.flow for s in sets]),
                        np.concatenate([s.valid for s in sets]), [x for s in sets for x in s.index])
else:
    pairs = concat_pairs(sets)
ds = FlowPairs(pairs)
total = 0.0
for i in range(len(ds)):
    total += float(ds[i][1].abs().mean())
status = dict(line.split(":", 1) for line in open("/proc/self/status").read().splitlines() if ":" in line)
kb = lambda k: int(status[k].split()[0]) / 1024
print(json.dumps({"pairs": len(ds), "rss_anon_mb": kb("RssAnon"), "hwm_mb": kb("VmHWM")}))
"""


def render(root: Path, frames: int) -> None:
    from clvo.cli.main import main

    assert main(["synth", "--preset", "flow", "--sequences", "00", "01", "--frames", str(frames), "--out", str(root), "--no-progress"]) == 0


def measure(root: Path, cache: Path, mode: str) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(root), str(cache), mode], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=200, help="pairs of the 1x set (two sequences of half as many frames each)")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for factor in (1, 4):
            root = Path(tmp) / f"x{factor}"
            render(root, args.pairs * factor // 2 + 1)
            for mode in ("in-memory", "memory-mapped"):
                m = measure(root, Path(tmp) / f"cache{factor}{mode}", mode)
                rows.append([f"{factor}x", str(m["pairs"]), mode, f"{m['rss_anon_mb']:.0f}", f"{m['hwm_mb']:.0f}"])
    print_table("Flow pretraining pairs at 64x192: memory after building the cache and one pass over every pair",
                ["pairs", "count", "loader", "RssAnon MB", "VmHWM MB"], rows)


if __name__ == "__main__":
    main()
