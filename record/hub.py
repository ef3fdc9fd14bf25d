"""Push a recorded dataset to the Hugging Face Hub with LeRobot's own uploader."""

from __future__ import annotations

from pathlib import Path

import httpx
from huggingface_hub import constants
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from record.card import card_kwargs
from record.dataset_spec import recording_info_of


class HubPushError(RuntimeError):
    """The push failed; the local dataset is untouched."""


def push_dataset(repo_id: str, root: Path, private: bool = False) -> str:
    """Upload the finalized dataset at ``root`` with its card and the codebase-version tag (``v3.0``).

    Returns the dataset's URL on the Hub.
    """
    dataset = LeRobotDataset(repo_id, root=root)
    kwargs = card_kwargs(recording_info_of(dataset.meta.features))
    try:
        dataset.push_to_hub(private=private, **kwargs)
    except (OSError, httpx.HTTPError) as err:  # huggingface_hub's HTTP and offline errors derive from these
        raise HubPushError(
            f"Could not push {root} to {constants.ENDPOINT} as '{repo_id}': {err}\n"
            f"The local dataset at {root} is intact. Check the network and `hf auth login`, then push it "
            f"again with: paramskill-record --push-only --repo-id {repo_id} --root {root}"
        ) from err
    return f"{constants.ENDPOINT}/datasets/{repo_id}"
