"""A fake of the Hugging Face Hub's HTTP API on loopback, so push tests never reach the internet.

It serves what ``LeRobotDataset.push_to_hub`` makes ``huggingface_hub`` 1.x send (read from its
``hf_api.py``, ``_commit_api.py``, ``_upload_pipeline.py`` and ``repocard.py``):

* ``POST /api/repos/create``: JSON ``{name, organization, type, visibility?}``; 409 with the repo ``url``
  when it exists (``create_repo(exist_ok=True)`` reads ``url`` from the 409 body too).
* ``POST /api/validate-yaml``: the dataset card check, made twice per card: by ``HfApi`` at the endpoint
  and by ``RepoCard.validate``, which hard-codes ``https://huggingface.co`` (see ``network_guard``).
* ``POST /api/{type}s/{ns}/{name}/preupload/{revision}``: answers ``uploadMode: "regular"`` and no remote
  ``oid`` for every file, so nothing goes through LFS or xet and no file is skipped as unchanged.
* ``POST /api/{type}s/{ns}/{name}/commit/{revision}``: NDJSON, a ``header`` line then ``file`` lines with
  base64 content (also ``deletedFile``/``deletedFolder``); the files are kept in memory.
* ``DELETE /api/{type}s/{ns}/{name}/tag/{tag}``: 404 with ``X-Error-Code: RevisionNotFound`` when the tag
  is missing, which ``hf_raise_for_status`` turns into ``RevisionNotFoundError``.
* ``POST /api/{type}s/{ns}/{name}/tag/{revision}``: JSON ``{tag, message?}``; 409 when the tag exists.

``GET /api/agent-harnesses`` (fetched by ``huggingface_hub``'s user-agent builder) gets a 404, which it
takes as "no agent" (and caches nothing). Anything else is answered 404 and recorded in
``FakeHub.unknown``, so a failing test shows what the client asked for. Writes need
``Authorization: Bearer <token>``, like the real Hub.

This module imports no ``huggingface_hub`` (only ``httpx``), so a subprocess can install the network
guard first without changing when ``huggingface_hub`` reads its environment variables.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
import threading
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import unquote, urlsplit

import httpx

TOKEN = "fake-token"
HUB_HOST = "huggingface.co"
LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})
_REPO_TYPES = {"models": "model", "datasets": "dataset", "spaces": "space"}
_URL_PREFIXES = {"model": "", "dataset": "datasets/", "space": "spaces/"}
_REPO_ROUTE = re.compile(
    r"^/api/(?P<kind>models|datasets|spaces)/(?P<repo_id>[^/]+/[^/]+)/(?P<action>preupload|commit|tag)/(?P<ref>[^/]+)$"
)
_REPO_ACTIONS = {("POST", "preupload"), ("POST", "commit"), ("DELETE", "tag"), ("POST", "tag")}
_EMPTY_OID = "0" * 40


@dataclass
class FakeRepo:
    repo_id: str
    repo_type: str
    visibility: str | None  # as sent by the client: "private", "public" or None (the org default)
    files: dict[str, bytes] = field(default_factory=dict)
    commits: list[dict] = field(default_factory=list)  # {"oid", "summary", "paths"}, oldest first
    tags: dict[str, str] = field(default_factory=dict)  # tag -> commit oid

    @property
    def head(self) -> str:
        return self.commits[-1]["oid"] if self.commits else _EMPTY_OID


@dataclass
class LoggedRequest:
    method: str
    path: str
    host: str
    status: int

    def __str__(self) -> str:
        return f"{self.method} {self.path} (Host: {self.host}) -> {self.status}"


class _HubError(Exception):
    def __init__(self, status: int, message: str, code: str | None = None, **fields):
        super().__init__(message)
        self.status, self.message, self.code, self.fields = status, message, code, fields


class FakeHub:
    """An in-memory Hub on ``127.0.0.1:<free port>``; ``start()``/``stop()`` it or use ``with``."""

    def __init__(self, token: str = TOKEN):
        self.token = token
        self.repos: dict[tuple[str, str], FakeRepo] = {}
        self.requests: list[LoggedRequest] = []
        self.unknown: list[str] = []
        self.validated_cards: list[tuple[str, str]] = []  # (Host header, card text)
        self._lock = threading.Lock()
        self._server = ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
        self._server.daemon_threads = True
        self._server.hub = self  # type: ignore[attr-defined]
        self._thread: threading.Thread | None = None

    @property
    def endpoint(self) -> str:
        return f"http://127.0.0.1:{self._server.server_address[1]}"

    def start(self) -> FakeHub:
        self._thread = threading.Thread(
            target=self._server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self._thread.start()
        return self

    def stop(self) -> None:
        self._server.shutdown()
        self._server.server_close()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def __enter__(self) -> FakeHub:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def repo(self, repo_id: str, repo_type: str = "dataset") -> FakeRepo:
        try:
            return self.repos[(repo_type, repo_id)]
        except KeyError:
            raise AssertionError(
                f"no {repo_type} repo '{repo_id}' on the fake hub\n{self.describe()}"
            ) from None

    def describe(self) -> str:
        """The request log, for assertion messages."""
        lines = [str(r) for r in self.requests] or ["(no requests)"]
        if self.unknown:
            lines.append("unknown requests: " + "; ".join(self.unknown))
        return "fake hub requests:\n  " + "\n  ".join(lines)

    # -- request handling (called from the server's threads) -------------------------------------------

    def handle(self, method: str, target: str, headers, body: bytes) -> tuple[int, dict[str, str], bytes]:
        path = urlsplit(target).path
        host = headers.get("Host", "")
        try:
            with self._lock:
                payload = self._route(method, path, host, headers, body)
            status, extra, data = 200, {}, json.dumps(payload).encode()
        except _HubError as err:
            extra = {"X-Error-Message": err.message}
            if err.code:
                extra["X-Error-Code"] = err.code
            status, data = err.status, json.dumps({"error": err.message, **err.fields}).encode()
        except Exception as err:  # a request the fake did not expect the shape of: say so, don't hang up
            with self._lock:
                self.unknown.append(f"{method} {path} (Host: {host}): fake hub failed: {err!r}")
            status, extra = 400, {"X-Error-Message": f"fake hub failed: {err!r}"}
            data = json.dumps({"error": extra["X-Error-Message"]}).encode()
        with self._lock:
            self.requests.append(LoggedRequest(method, target, host, status))
        return status, {"Content-Type": "application/json", **extra}, data

    def _route(self, method: str, path: str, host: str, headers, body: bytes) -> dict:
        base = f"http://{host}" if host.split(":")[0] in LOOPBACK_HOSTS else f"https://{host}"
        if method == "POST" and path == "/api/validate-yaml":
            self.validated_cards.append((host, json.loads(body)["content"]))
            return {"errors": [], "warnings": []}
        if method == "GET" and path == "/api/agent-harnesses":
            # huggingface_hub's user-agent builder: on an error it assumes no agent and caches nothing.
            raise _HubError(404, "fake hub: no agent harness registry")
        if method == "POST" and path == "/api/repos/create":
            self._check_auth(headers)
            return self._create_repo(json.loads(body), base)
        match = _REPO_ROUTE.match(path)
        if match is None or (method, match["action"]) not in _REPO_ACTIONS:
            raise self._unknown(method, path, host)
        self._check_auth(headers)
        repo_type, repo_id = _REPO_TYPES[match["kind"]], match["repo_id"]
        action, ref = match["action"], unquote(match["ref"])
        repo = self.repos.get((repo_type, repo_id))
        if repo is None:
            raise _HubError(404, f"Repository not found: {repo_type} '{repo_id}'", "RepoNotFound")
        if method == "POST" and action == "preupload":
            self._check_branch(ref)
            files = json.loads(body)["files"]
            return {
                "files": [
                    {"path": f["path"], "uploadMode": "regular", "shouldIgnore": False, "oid": None}
                    for f in files
                ],
                "commitOid": repo.head,
            }
        if method == "POST" and action == "commit":
            self._check_branch(ref)
            return self._commit(repo, body, base)
        if method == "DELETE" and action == "tag":
            if ref not in repo.tags:
                raise _HubError(404, f"Invalid rev id: {ref}", "RevisionNotFound")
            del repo.tags[ref]
            return {}
        if method == "POST" and action == "tag":
            revision = repo.head if ref == "main" else ref
            if not any(c["oid"] == revision for c in repo.commits):
                raise _HubError(404, f"Invalid rev id: {ref}", "RevisionNotFound")
            tag = json.loads(body)["tag"]
            if tag in repo.tags:
                raise _HubError(409, f"Tag {tag} already exists")
            repo.tags[tag] = revision
            return {}
        raise AssertionError(f"unhandled repo action {method} {action}")

    def _unknown(self, method: str, path: str, host: str) -> _HubError:
        self.unknown.append(f"{method} {path} (Host: {host})")
        return _HubError(404, f"fake hub: no route for {method} {path}")

    def _check_auth(self, headers) -> None:
        if headers.get("Authorization") != f"Bearer {self.token}":
            raise _HubError(401, "Invalid credentials in Authorization header")

    @staticmethod
    def _check_branch(revision: str) -> None:
        if revision != "main":  # the fake has one branch
            raise _HubError(404, f"Invalid rev id: {revision}", "RevisionNotFound")

    def _create_repo(self, payload: dict, base: str) -> dict:
        repo_type = payload.get("type") or "model"
        name, org = payload["name"], payload.get("organization")
        repo_id = f"{org}/{name}" if org else name
        url = f"{base}/{_URL_PREFIXES[repo_type]}{repo_id}"
        if (repo_type, repo_id) in self.repos:
            raise _HubError(409, f"You already created this {repo_type} repo", url=url)
        self.repos[(repo_type, repo_id)] = FakeRepo(repo_id, repo_type, payload.get("visibility"))
        return {"url": url, "name": repo_id, "id": hashlib.sha1(repo_id.encode()).hexdigest()[:24]}

    def _commit(self, repo: FakeRepo, body: bytes, base: str) -> dict:
        lines = [json.loads(line) for line in body.splitlines() if line.strip()]
        if not lines or lines[0].get("key") != "header":
            raise _HubError(400, "commit payload must start with a header line")
        files = dict(repo.files)
        paths = []
        for line in lines[1:]:
            key, value = line["key"], line["value"]
            if key == "file":
                if value.get("encoding") != "base64":
                    raise _HubError(400, f"fake hub: unsupported encoding {value.get('encoding')!r}")
                files[value["path"]] = base64.b64decode(value["content"])
            elif key == "deletedFile":
                files.pop(value["path"], None)
            elif key == "deletedFolder":
                prefix = value["path"].rstrip("/") + "/"
                files = {p: c for p, c in files.items() if not p.startswith(prefix)}
            else:  # lfsFile: preupload never asks for LFS, so this is a client/fake mismatch
                self.unknown.append(f"commit line {key!r} for {value.get('path')}")
                raise _HubError(400, f"fake hub: unsupported commit line {key!r}")
            paths.append(value["path"])
        oid = hashlib.sha1(repo.head.encode() + body).hexdigest()
        repo.files = files
        repo.commits.append({"oid": oid, "summary": lines[0]["value"].get("summary"), "paths": paths})
        return {
            "success": True,
            "commitOid": oid,
            "commitUrl": f"{base}/{_URL_PREFIXES[repo.repo_type]}{repo.repo_id}/commit/{oid}",
            "hookOutput": "",
        }


class _Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"

    def _serve(self) -> None:
        body = self._read_body()
        hub: FakeHub = self.server.hub  # type: ignore[attr-defined]
        status, headers, data = hub.handle(self.command, self.path, self.headers, body)
        self.send_response(status)
        for name, value in headers.items():
            self.send_header(name, value)
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def _read_body(self) -> bytes:
        if self.headers.get("Transfer-Encoding", "").lower() == "chunked":
            chunks = []
            while True:
                size = int(self.rfile.readline().split(b";")[0].strip(), 16)
                if size == 0:
                    while self.rfile.readline() not in (b"\r\n", b"\n", b""):
                        pass
                    return b"".join(chunks)
                chunks.append(self.rfile.read(size))
                self.rfile.readline()
        return self.rfile.read(int(self.headers.get("Content-Length") or 0))

    do_GET = do_POST = do_PUT = do_DELETE = do_HEAD = _serve

    def log_message(self, format: str, *args) -> None:  # the hub keeps its own log
        pass


def network_guard(endpoint: str):
    """A replacement for ``httpx.HTTPTransport.handle_request`` that keeps a process off the internet.

    Requests to ``huggingface.co`` go to ``endpoint`` instead (their ``Host`` header still says
    ``huggingface.co``): ``RepoCard.validate`` posts the card to ``https://huggingface.co/api/validate-yaml``
    whatever ``HF_ENDPOINT`` says. Requests to loopback pass; any other host fails with ``ConnectError``.
    """
    target = httpx.URL(endpoint)
    real_handle_request = httpx.HTTPTransport.handle_request

    def handle_request(transport: httpx.HTTPTransport, request: httpx.Request) -> httpx.Response:
        host = request.url.host
        if host == HUB_HOST:
            request.url = request.url.copy_with(scheme=target.scheme, host=target.host, port=target.port)
        elif host not in LOOPBACK_HOSTS:
            raise httpx.ConnectError(
                f"fake hub network guard: refusing to reach {request.url}", request=request
            )
        return real_handle_request(transport, request)

    return handle_request


def install_network_guard(endpoint: str) -> None:
    """Install ``network_guard`` for the rest of this process (a test's subprocess)."""
    httpx.HTTPTransport.handle_request = network_guard(endpoint)  # type: ignore[method-assign]
