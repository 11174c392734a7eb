"""Samplers whose draws belong to the epoch: they run in the main process, where Lightning calls
``set_epoch`` before it starts an epoch's iterator, and hand each index to the dataset as
``(epoch, i)``. DataLoader workers therefore never read an epoch from a stale copy of the
dataset, and a resumed run draws what the uninterrupted run drew, with or without workers."""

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

    def __init__(self, n: int):
        self.n, self.epoch = n, 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def _indices(self) -> list[int]:
        rank, world = rank_and_world()
        total = -(-self.n // world) * world
        return [i % self.n for i in range(rank, total, world)]

    def __iter__(self):
        return iter([(self.epoch, i) for i in self._indices()])

    def __len__(self) -> int:
        return len(self._indices())
