"""The windowed composition layer (paper Eq. 10) on 6-vectors, forward + backward, CPU.

clvo's layer (matrices, loop over the window) against a loop over time steps, and against roma
where it is installed (``pip install roma``; not a clvo dependency).
Run: .venv/bin/python benchmarks/bench_geometry.py
"""

import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import best_of, print_table  # noqa: E402

from clvo.geometry import matrix_to_pose, pose_to_matrix, windowed_composite_poses  # noqa: E402

torch.set_num_threads(1)


def loop_over_time(p: torch.Tensor, w: int) -> torch.Tensor:
    """Baseline: one composite at a time, as a straightforward implementation writes it."""
    T = pose_to_matrix(p)
    out = []
    for t in range(w, p.shape[1] + 1):
        acc = T[:, t - w]
        for k in range(t - w + 1, t):
            acc = acc @ T[:, k]
        out.append(matrix_to_pose(acc))
    return torch.stack(out, 1)


def roma_layer():
    try:
        import roma
    except ImportError:
        return None

    def f(p: torch.Tensor, w: int) -> torch.Tensor:
        R = roma.euler_to_rotmat("ZYX", p[..., [5, 4, 3]])
        tr = p[..., :3]
        n = p.shape[1] - w + 1
        accR, acct = R[:, :n], tr[:, :n]
        for k in range(1, w):
            acct = acct + (accR @ tr[:, k : k + n, :, None])[..., 0]
            accR = accR @ R[:, k : k + n]
        e = roma.rotmat_to_euler("ZYX", accR)[..., [2, 1, 0]]
        return torch.cat([acct, e], -1)

    return f


def fwd_bwd(fn, B, T, w):
    p = (torch.randn(B, T, 6) * 0.01).requires_grad_(True)

    def run():
        fn(p, w).square().sum().backward()

    return run


def main():
    candidates = [("clvo windowed_composite_poses", windowed_composite_poses), ("loop over time steps", loop_over_time)]
    r = roma_layer()
    if r is not None:
        candidates.append(("roma (Euler, rotmat products)", r))
    check = torch.randn(4, 9, 6, dtype=torch.float64) * 0.1
    for name, fn in candidates:
        torch.testing.assert_close(fn(check, 3), windowed_composite_poses(check, 3), atol=1e-9, rtol=0, msg=name)
    rows = []
    for B, T, w in [(32, 7, 2), (32, 7, 3), (32, 20, 3), (8, 100, 3)]:
        base = None
        for name, fn in candidates:
            t = best_of(fwd_bwd(fn, B, T, w), repeat=20, warmup=3) * 1e3
            base = base or t
            rows.append([f"B={B} T={T} w={w}", name, f"{t:.3f}", f"{t / base:.2f}"])
    print_table("Windowed composition, float32, forward + backward, 1 thread; best of 20 (ms)", ["shape", "implementation", "ms", "x clvo"], rows)


if __name__ == "__main__":
    main()
