"""Samplers whose draws belong to the epoch: they run in the main process and hand each index to
the dataset as ``(epoch, i)``, so DataLoader workers never read an epoch from a stale copy of
the dataset. The epoch is read when the iterator starts, from ``epoch_source`` where given (the fit loop's
epoch in progress): Lightning starts a resumed run's first iterator before it calls
``set_epoch``, and with workers that iterator has fetched its first samples by then."""

import torch
from torch.utils.data import Sampler


def rank_and_world() -> tuple[int, int]:
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        return torch.distributed.get_rank(), torch.distributed.get_world_size()
    return 0, 1


class EpochSampler(Sampler):
    """Yields ``(epoch, i)`` for this rank's share of i in range(n): rank r of w takes
    r, r + w, ... (so ranks never share a sample; n is padded by repetition to a multiple of w).
    Use with ``Trainer(use_distributed_sampler=False)``."""

    def __init__(self, n: int, epoch_source=None):
        self.n, self.epoch, self.epoch_source = n, 0, epoch_source

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def current_epoch(self) -> int:
        return int(self.epoch_source()) if self.epoch_source is not None else self.epoch

    def _indices(self) -> list[int]:
        rank, world = rank_and_world()
        total = -(-self.n // world) * world
        return [i % self.n for i in range(rank, total, world)]

    def __iter__(self):
        epoch = self.current_epoch()
        return iter([(epoch, i) for i in self._indices()])

    def __len__(self) -> int:
        return len(self._indices())
