import os
from pathlib import Path

import pytest

if os.environ.get("PYTEST_XDIST_WORKER"):
    # `make test` runs two workers on two cores: one thread each, also in the commands the tests
    # start, since two processes of two threads on two cores lose far more to waiting than they gain.
    os.environ["OMP_NUM_THREADS"] = os.environ["MKL_NUM_THREADS"] = "1"
    import torch

    torch.set_num_threads(1)

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def shared(*parts) -> Path:
    """A file under ../shared/data, or a skip that says why it is absent."""
    p = SHARED_DATA.joinpath(*parts)
    if not p.exists():
        pytest.skip(f"{p} is absent: the real KITTI/TUM/EuRoC data lives in ../shared/data beside the clone")
    return p


def pytest_collection_modifyitems(config, items):
    """Tests marked ``slow(seconds)`` start first, longest first, each followed by a quick one:
    ``make test`` runs two workers (pytest-xdist, ``--dist loadgroup``) that each hold the few tests
    they run next; a long test started last would run alone while the other core idles, and two
    long ones queued on one worker would run one after the other. A module marked ``xdist_group``
    runs on one worker, so that its module-scoped fixture (a reproduction, a render, an export) is
    built once rather than on both."""
    def seconds(item):
        mark = item.get_closest_marker("slow")
        return mark.args[0] if mark and mark.args else 0

    slow = sorted((i for i in items if seconds(i)), key=lambda i: -seconds(i))
    quick = [i for i in items if not seconds(i)]
    items[:] = [i for pair in zip(slow, quick) for i in pair] + slow[len(quick):] + quick[len(slow):]
