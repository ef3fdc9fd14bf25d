"""Pushing a recorded dataset to the Hub, against a fake Hub on loopback (this machine has no internet).

``record.hub.push_dataset`` runs in this process, with ``huggingface_hub``'s import-time copies of
``HF_ENDPOINT``/``HF_HUB_OFFLINE`` patched; ``paramskill-record --push-only`` runs in a subprocess that gets
them from its environment only, as for a user.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from urllib.parse import urlsplit

import httpx
import numpy as np
import pytest
from fake_hub import HUB_HOST, TOKEN, FakeHub, network_guard
from huggingface_hub import constants, hf_api
from huggingface_hub.errors import OfflineModeIsEnabled
from lerobot.datasets.dataset_metadata import CODEBASE_VERSION
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from record.dataset_spec import GOAL_KEY, RecordingInfo
from record.hub import HubPushError, push_dataset

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parents[1]
REPO_ID = "paramskill-test/button2d_tiny"
RECORDING = RecordingInfo(
    env="button2d",
    gym_id="sim_envs/Button2D-v0",
    goal_repr="index",
    layout="grid",
    visual="buttons",
    goals=["r0c0", "r2c2"],
    goal_tasks={"r0c0": "press the button in row 0, column 0", "r2c2": "press the button in row 2, column 2"},
    goal_space_low=[0.0, 0.0],
    goal_space_high=[2.0, 2.0],
)
FRAMES_PER_EPISODE = 3

# `python -m record`, after installing the network guard (it imports httpx only, not huggingface_hub).
CLI_BOOTSTRAP = (
    "import os, runpy, fake_hub; fake_hub.install_network_guard(os.environ['HF_ENDPOINT']); "
    "runpy.run_module('record', run_name='__main__', alter_sys=True)"
)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """A tiny finalized LeRobotDataset (2 episodes of 3 frames, PNG images in parquet) with recording info."""
    root = tmp_path_factory.mktemp("recorded") / "dataset"
    features = {
        "observation.images.rgb": {
            "dtype": "image",
            "shape": (8, 10, 3),
            "names": ["height", "width", "channels"],
        },
        GOAL_KEY: {
            "dtype": "float32",
            "shape": (2,),
            "names": ["row", "col"],
            "info": {"paramskill": asdict(RECORDING)},
        },
        "action": {"dtype": "float32", "shape": (2,), "names": ["vx", "vy"]},
    }
    dataset = LeRobotDataset.create(REPO_ID, fps=10, features=features, root=root, use_videos=False)
    rng = np.random.default_rng(0)
    for goal in RECORDING.goals:
        tau = np.array([int(goal[1]), int(goal[3])], dtype=np.float32)
        for _ in range(FRAMES_PER_EPISODE):
            dataset.add_frame(
                {
                    "observation.images.rgb": rng.integers(0, 256, (8, 10, 3), dtype=np.uint8),
                    GOAL_KEY: tau,
                    "action": rng.standard_normal(2).astype(np.float32),
                    "task": RECORDING.goal_tasks[goal],
                }
            )
        dataset.save_episode()
    dataset.finalize()
    return root


@pytest.fixture
def dataset_root(recorded: Path, tmp_path: Path) -> Path:
    root = tmp_path / "dataset"
    shutil.copytree(recorded, root)
    return root


@pytest.fixture
def fake_hub():
    with FakeHub() as hub:
        yield hub


@pytest.fixture
def dead_endpoint():
    """A loopback port with nothing listening: bound but never listening, so connects are refused."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        yield f"http://127.0.0.1:{sock.getsockname()[1]}"


def point_hub_client_at(monkeypatch: pytest.MonkeyPatch, endpoint: str) -> None:
    """What HF_ENDPOINT/HF_TOKEN (and no HF_HUB_OFFLINE) would do if set before huggingface_hub's import."""
    monkeypatch.setenv("HF_ENDPOINT", endpoint)
    monkeypatch.setenv("HF_TOKEN", TOKEN)
    monkeypatch.delenv("HF_HUB_OFFLINE", raising=False)
    monkeypatch.setattr(constants, "ENDPOINT", endpoint)
    monkeypatch.setattr(constants, "HF_HUB_OFFLINE", False)
    monkeypatch.setattr(hf_api.api, "endpoint", endpoint)  # the module-level HfApi behind `upload_file`
    monkeypatch.setattr(httpx.HTTPTransport, "handle_request", network_guard(endpoint))


def snapshot(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def assert_pushed(hub: FakeHub, local: dict[str, bytes]) -> None:
    """Every local file arrived byte for byte, plus the card; the version tag points at the last commit."""
    assert hub.unknown == [], hub.describe()
    repo = hub.repo(REPO_ID, "dataset")
    assert {path.split("/")[0] for path in local} == {"data", "meta"}
    assert set(repo.files) == set(local) | {"README.md"}, hub.describe()
    for path, content in local.items():
        assert repo.files[path] == content, f"{path} differs on the fake hub"
    card = repo.files["README.md"].decode()
    assert RECORDING.env in card and RECORDING.gym_id in card
    assert "paramskill" in card.split("---")[1]  # a tag in the card's YAML header
    assert repo.tags == {CODEBASE_VERSION: repo.head}, hub.describe()


@pytest.mark.parametrize("private", [False, True], ids=["public", "private"])
def test_push_uploads_files_card_and_version_tag(fake_hub, dataset_root, monkeypatch, private):
    point_hub_client_at(monkeypatch, fake_hub.endpoint)
    local = snapshot(dataset_root)

    url = push_dataset(REPO_ID, dataset_root, private=private)

    assert url == f"{fake_hub.endpoint}/datasets/{REPO_ID}"
    assert_pushed(fake_hub, local)
    assert fake_hub.repo(REPO_ID, "dataset").visibility == ("private" if private else "public")
    # The first push finds no tag to delete: a 404 RevisionNotFound, which LeRobot suppresses.
    assert [r.status for r in fake_hub.requests if r.method == "DELETE"] == [404], fake_hub.describe()
    # The card is validated by HfApi at the endpoint and by RepoCard.validate at a hard-coded huggingface.co.
    assert {host for host, _ in fake_hub.validated_cards} == {urlsplit(fake_hub.endpoint).netloc, HUB_HOST}
    assert snapshot(dataset_root) == local


def test_push_again_moves_the_version_tag(fake_hub, dataset_root, monkeypatch):
    """A re-push (the retry the error message suggests) reuses the repo and re-tags the new head."""
    point_hub_client_at(monkeypatch, fake_hub.endpoint)
    local = snapshot(dataset_root)
    push_dataset(REPO_ID, dataset_root)
    first_head = fake_hub.repo(REPO_ID, "dataset").head

    push_dataset(REPO_ID, dataset_root)

    assert fake_hub.repo(REPO_ID, "dataset").head != first_head
    assert_pushed(fake_hub, local)
    creates = [r.status for r in fake_hub.requests if r.path == "/api/repos/create"]
    assert creates == [200, 409]


@pytest.mark.parametrize("offline", [False, True], ids=["nothing-listening", "HF_HUB_OFFLINE"])
def test_push_without_network_keeps_dataset_and_says_how_to_retry(
    dead_endpoint, dataset_root, monkeypatch, offline
):
    point_hub_client_at(monkeypatch, dead_endpoint)
    if offline:
        monkeypatch.setenv("HF_HUB_OFFLINE", "1")
        monkeypatch.setattr(constants, "HF_HUB_OFFLINE", True)
    before = snapshot(dataset_root)

    with pytest.raises(HubPushError) as excinfo:
        push_dataset(REPO_ID, dataset_root)

    message = str(excinfo.value)
    assert f"Could not push {dataset_root} to {dead_endpoint} as '{REPO_ID}'" in message
    assert f"The local dataset at {dataset_root} is intact" in message
    assert f"paramskill-record --push-only --repo-id {REPO_ID} --root {dataset_root}" in message
    assert isinstance(excinfo.value.__cause__, OfflineModeIsEnabled if offline else httpx.ConnectError)
    assert snapshot(dataset_root) == before
    reloaded = LeRobotDataset(REPO_ID, root=dataset_root)
    assert (reloaded.num_episodes, reloaded.num_frames) == (2, 2 * FRAMES_PER_EPISODE)


def start_cli(endpoint: str, root: Path, hf_home: Path) -> subprocess.Popen:
    """``python -m record --push-only`` with the Hub settings in its environment, HF_HUB_OFFLINE unset."""
    env = {key: value for key, value in os.environ.items() if key != "HF_HUB_OFFLINE"}
    python_path = [str(HERE), *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))]
    env.update(HF_ENDPOINT=endpoint, HF_TOKEN=TOKEN, HF_HOME=str(hf_home))
    env["PYTHONPATH"] = os.pathsep.join(python_path)
    args = ["--repo-id", REPO_ID, "--root", str(root), "--push-only"]
    return subprocess.Popen(
        [sys.executable, "-c", CLI_BOOTSTRAP, *args],
        cwd=REPO_ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@dataclass
class CliRun:
    """One ``--push-only`` subprocess; ``finish()`` waits for it."""

    root: Path
    before: dict[str, bytes]
    proc: subprocess.Popen
    returncode: int | None = None
    stdout: str = ""
    stderr: str = ""

    def finish(self) -> CliRun:
        if self.returncode is None:
            try:
                self.stdout, self.stderr = self.proc.communicate(timeout=120)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.stdout, self.stderr = self.proc.communicate()
            self.returncode = self.proc.returncode
        return self


@pytest.fixture(scope="module")
def cli_runs(recorded, tmp_path_factory):
    """Both CLI pushes, started side by side, one to a fake hub and one to a dead port:
    ``(hub, {"hub": CliRun, "dead": CliRun}, dead_endpoint)``."""
    with FakeHub() as hub, socket.socket() as dead:
        dead.bind(("127.0.0.1", 0))  # bound, never listening: connects are refused
        dead_endpoint = f"http://127.0.0.1:{dead.getsockname()[1]}"
        runs = {}
        for name, endpoint in (("hub", hub.endpoint), ("dead", dead_endpoint)):
            root = tmp_path_factory.mktemp(f"cli_{name}") / "dataset"
            shutil.copytree(recorded, root)
            runs[name] = CliRun(root, snapshot(root), start_cli(endpoint, root, root.parent / "hf_home"))
        try:
            yield hub, runs, dead_endpoint
        finally:
            for run in runs.values():
                run.finish()


@pytest.fixture(scope="module", autouse=True)
def start_cli_runs_first(request):
    """Each CLI subprocess spends seconds importing torch: when a CLI test is selected, start them before
    the in-process tests so that they overlap."""
    items = [item for item in request.session.items if item.module is request.module]
    if any("cli_runs" in item.fixturenames for item in items):
        request.getfixturevalue("cli_runs")


def test_cli_push_only(cli_runs):
    hub, runs, _ = cli_runs
    run = runs["hub"].finish()

    assert run.returncode == 0, f"{run.stderr}\n{hub.describe()}"
    assert f"pushed: {hub.endpoint}/datasets/{REPO_ID}" in run.stdout
    assert_pushed(hub, run.before)
    assert hub.repo(REPO_ID, "dataset").visibility == "public"
    # The subprocess's network guard sent RepoCard.validate's hard-coded huggingface.co call to the fake.
    assert {host for host, _ in hub.validated_cards} == {urlsplit(hub.endpoint).netloc, HUB_HOST}
    assert snapshot(run.root) == run.before


def test_cli_push_only_without_network_exits_2_with_the_retry_command(cli_runs):
    _, runs, dead_endpoint = cli_runs
    run = runs["dead"].finish()

    assert run.returncode == 2, run.stderr
    assert f"paramskill-record: error: Could not push {run.root} to {dead_endpoint}" in run.stderr
    assert f"The local dataset at {run.root} is intact" in run.stderr
    assert f"paramskill-record --push-only --repo-id {REPO_ID} --root {run.root}" in run.stderr
    assert f'File "{REPO_ROOT / "record"}' not in run.stderr  # a message, not a traceback through record/
    assert snapshot(run.root) == run.before
