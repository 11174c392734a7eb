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


PEAK = pytest.StashKey[float]()


def pytest_configure(config):
    if not os.environ.get("PYTEST_XDIST_WORKER"):  # once, before the workers start: the idle machine's
        import importlib.util

        spec = importlib.util.spec_from_file_location("_timing", Path(__file__).resolve().parents[1] / "benchmarks" / "_timing.py")
        timing = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(timing)
        config.stash[PEAK] = timing.matmul_peak_gflops()


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """The run's time means little without the machine's speed (these machines differ by up to
    3.7x): the summary ends with the float32 matmul peak measured as the run began."""
    if PEAK in config.stash:
        terminalreporter.write_line(f"float32 matmul peak at the start: {config.stash[PEAK]:.0f} GFLOP/s")

