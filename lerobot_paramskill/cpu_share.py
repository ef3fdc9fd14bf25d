"""The OpenMP threads and data-loading workers of `lerobot-train` runs sharing a small CPU machine.

LeRobot leaves both to the user, and on 2 cores its defaults oversubscribe them (see `CpuShare`). The main
job and `paramskill-sweep` pass these to the runs they start.
"""

from __future__ import annotations

import os
from dataclasses import dataclass


@dataclass(frozen=True)
class CpuShare:
    """How one of ``jobs`` concurrent runs uses its share of the cores (``env``: for its subprocess).

    The model's OpenMP threads and LeRobot's data-loading workers must not outnumber the cores: on 2 cores
    the default (2 torch threads + 2 workers) trains at 368 samples/s, 1 thread + 1 worker at 584, and two
    concurrent runs with 1 thread and no worker each at 333 + 318 (measured with lerobot-train, batch 32).
    """

    threads: int
    num_workers: int

    @classmethod
    def of(cls, jobs: int, cpus: int | None = None) -> CpuShare:
        share = max(1, (cpus or os.cpu_count() or 1) // jobs)
        if share == 1:  # a worker process would only take turns with the training loop on one core
            return cls(threads=1, num_workers=0)
        workers = max(1, share // 4)  # one worker decodes ~1000 frames/s, what ~3 threads of training use
        return cls(threads=share - workers, num_workers=workers)

    @property
    def env(self) -> dict[str, str]:
        return {"OMP_NUM_THREADS": str(self.threads), "MKL_NUM_THREADS": str(self.threads)}
