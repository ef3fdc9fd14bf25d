"""A LeRobotDataset writer whose root always holds a finalized dataset that LeRobot loads.

LeRobot's writer keeps a parquet file open for the whole recording and rewrites ``meta/info.json`` after each
episode, so a process killed mid-recording leaves a root LeRobot cannot read. Here the writer works in a
staging copy next to the root and *commits* every few seconds: it finalizes the staging copy and swaps it
in with two renames. A kill therefore loses at most the episodes since the last commit, never the root.

Making a staging copy is cheap: data and video files are hard links, because a resumed LeRobot writer only
ever appends *new* files; only the small files it rewrites in place (``meta/*.json``, ``meta/tasks.parquet``,
the card) are really copied.
"""

from __future__ import annotations

import os
import shutil
import signal
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

from lerobot.datasets.lerobot_dataset import LeRobotDataset

# Files a resumed writer rewrites in place; everything else in a finalized dataset is immutable.
_REWRITTEN_IN_PLACE = {"info.json", "stats.json", "tasks.parquet", "README.md"}


def staging_dir(root: Path) -> Path:
    return root.parent / f".{root.name}.staging"


def previous_dir(root: Path) -> Path:
    return root.parent / f".{root.name}.previous"


def recover(root: Path) -> None:
    """Bring ``root`` back to its last committed state after a crash."""
    previous, staging = previous_dir(root), staging_dir(root)
    if not root.exists() and previous.exists():  # killed between the two renames of a commit
        previous.rename(root)
    for leftover in (staging, previous):
        if leftover.exists():
            shutil.rmtree(leftover)


def _link_or_copy(src: str, dst: str) -> None:
    if Path(src).name in _REWRITTEN_IN_PLACE:
        shutil.copy2(src, dst)
    else:
        os.link(src, dst)


@contextmanager
def _uninterruptible():
    """Defer SIGINT/SIGTERM while a commit swaps directories."""
    received: list[int] = []
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    for sig in handlers:
        signal.signal(sig, lambda signum, _frame: received.append(signum))
    try:
        yield
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        if received:
            signal.raise_signal(received[0])


class CommittingDatasetWriter:
    """Appends episodes to the LeRobotDataset at ``root`` with crash-safe periodic commits.

    Args:
        repo_id: Dataset repo id.
        root: Where the committed dataset lives.
        create: Called with the staging path when ``root`` does not exist yet; returns a new write-mode
            ``LeRobotDataset`` there (``LeRobotDataset.create(..., root=path)``).
        commit_every_s: Seconds between commits; a killed process loses at most this much recording.
        on_commit: Called with the committed root after each commit (e.g. to write the dataset card).
        writer_kwargs: Passed to ``LeRobotDataset.resume`` (image writer threads and the like).
    """

    def __init__(
        self,
        repo_id: str,
        root: Path,
        create: Callable[[Path], LeRobotDataset],
        commit_every_s: float = 10.0,
        on_commit: Callable[[Path], None] | None = None,
        writer_kwargs: dict | None = None,
    ):
        self.repo_id = repo_id
        self.root = Path(root)
        self.commit_every_s = commit_every_s
        self._on_commit = on_commit
        self._writer_kwargs = writer_kwargs or {}
        self._uncommitted = 0
        self._last_commit = time.monotonic()
        recover(self.root)
        self.dataset = self._open_staging(create)

    def _open_staging(self, create: Callable[[Path], LeRobotDataset] | None = None) -> LeRobotDataset:
        staging = staging_dir(self.root)
        if not self.root.exists():
            assert create is not None, "the committed root vanished"
            return create(staging)
        shutil.copytree(self.root, staging, copy_function=_link_or_copy)
        return LeRobotDataset.resume(self.repo_id, root=staging, **self._writer_kwargs)

    @property
    def num_episodes(self) -> int:
        return self.dataset.meta.total_episodes

    def add_episode(self, frames: list[dict]) -> None:
        """Write one whole episode (each frame a dict for ``add_frame``, ``task`` included)."""
        for frame in frames:
            self.dataset.add_frame(frame)
        self.dataset.save_episode()
        self._uncommitted += 1
        if time.monotonic() - self._last_commit >= self.commit_every_s:
            self.commit()

    def commit(self, reopen: bool = True) -> None:
        """Finalize the staging copy and make it the committed root."""
        with _uninterruptible():
            self.dataset.finalize()
            staging, previous = staging_dir(self.root), previous_dir(self.root)
            if self._uncommitted:
                if self.root.exists():
                    self.root.rename(previous)
                staging.rename(self.root)
                if previous.exists():
                    shutil.rmtree(previous)
                if self._on_commit is not None:
                    self._on_commit(self.root)
            elif staging.exists():
                shutil.rmtree(staging)
            self._uncommitted = 0
            self._last_commit = time.monotonic()
            if reopen:
                self.dataset = self._open_staging()

    def close(self) -> None:
        """Commit what is pending and release the writer."""
        self.commit(reopen=False)
