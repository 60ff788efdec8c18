"""A stand-in for SFMC's web API, on 127.0.0.1, in a process of its own, for the tests and benchmarks.

Written from the public description of the API (SFMC-API-Python's docs/openapi.yaml,
the SFMC User Manual's appendix E as it is cited), not from GENIoS's client:

    POST /sfmc/api/signin                     {"clientId", "secret"} -> {"token"}
    GET  /sfmc/api/v1/gliders/{g}             {"data": {"id", "name", "state"}}
    GET  /sfmc/api/v1/glider-folder-file-listing/{g}/{folder}?page=&filter=&lastModifiedAfter=
                                              {"limit": 20, "results": [{"fileName", "dateTimeModified", "fileSize"}]}
    GET  /sfmc/api/v1/download-glider-file/{g}/{folder}/{file}     the raw bytes
    PUT  /sfmc/api/v1/upload-glider-files/{g}/{folder}             multipart, field `files` repeated; 200, empty
    DELETE /sfmc/api/v1/delete-glider-file/{g}/{folder}/{file}     to-glider, to-science, configuration only

Every call but sign-in needs `Authorization: Bearer <token>`; a token expires after
`token_ttl_s` (then 401). Listings are pages of 20 by name; `lastModifiedAfter` is
`yyyyMMddHHmm` and includes that minute; times are `YYYY-MM-DD HH:MM:SS`, the file's
mtime in UTC. The glider's folders are a folder tree on this machine
(`<root>/<glider>/<folder>/`), so a test writes the dockserver's side directly (a
new log, an 8.3 name renamed later keeping its time) and looks at what GENIoS left.

Fault knobs, set with `POST /_control` (JSON), each for one glider or all, `count`
times (-1: until cleared), `match` a part of "METHOD kind path":

    {"faults": [{"kind": "500" | "429" | "empty200" | "drop_before" | "drop_after" | "slow" | "freeze"
                        | "shift_pages" | "corrupt" | "drip", "glider": "g", "match": "upload-glider-files/g/to-glider", "count": 3,
                 "retry_ms": 5000, "delay_s": 2.0}],
     "token_ttl_s": 30, "state": {"g": "connected"}}

`drop_after` does the request's work and closes the connection without an answer (an
upload whose outcome the client cannot know); `shift_pages` adds a file to the folder
while a listing is being read page by page; `corrupt` changes a download's last byte;
`drip` sends the answer a byte every `delay_s` (a link that never quite times out). `GET /_stats` counts the requests by glider
and kind, `POST /_reset` clears them and the faults.

    python -m tests.sfmc_server ROOT --client-id ID --secret SECRET [--port 0] [--cert PEM --key PEM]

prints `listening on PORT` once it answers.
"""
from __future__ import annotations

import argparse
import fnmatch
import json
import os
import secrets
import socket
import sys
import threading
import time
from datetime import datetime, timezone
from email.parser import BytesParser
from email.policy import HTTP
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qs, unquote, urlsplit

PAGE = 20
API = "/sfmc/api"
DELETABLE = ("to-glider", "to-science", "configuration")
UPLOADABLE = ("to-glider", "to-science", "from-glider")
FOLDERS = ("logs", "to-glider", "from-glider", "archive", "to-science", "configuration")


class State:
    def __init__(self, root: Path, client_id: str, secret: str):
        self.root, self.client_id, self.secret = root, client_id, secret
        self.tokens: dict[str, float] = {}
        self.token_ttl_s = 3600.0
        self.faults: list[dict] = []
        self.glider_state: dict[str, str] = {}
        self.stats: dict[str, int] = {}
        self.lock = threading.Lock()

    def count(self, glider: str, kind: str) -> None:
        with self.lock:
            key = f"{glider} {kind}"
            self.stats[key] = self.stats.get(key, 0) + 1

    def fault(self, glider: str, kind_of_call: str, later_page: bool = False) -> dict | None:
        """The first fault that applies to this call, used up once (shift_pages: by a page after the first)."""
        with self.lock:
            for f in self.faults:
                if f.get("kind") == "shift_pages" and not later_page:
                    continue
                if f.get("glider") not in (None, glider):
                    continue
                if f.get("match") and f["match"] not in kind_of_call:
                    continue
                if f.get("count", -1) == 0:
                    continue
                if f.get("count", -1) > 0:
                    f["count"] -= 1
                return dict(f)
        return None


def _stamp(t: float) -> str:
    return datetime.fromtimestamp(t, timezone.utc).strftime("%Y-%m-%d %H:%M:%S")


class Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    disable_nagle_algorithm = True     # headers and body go in two writes: no 40 ms wait for an ACK
    state: State

    def log_message(self, *args) -> None:   # quiet
        pass

    # -- plumbing ------------------------------------------------------------------

    def _send(self, status: int, body: bytes = b"", ctype: str = "application/json", headers: dict | None = None,
              drip: float = 0.0) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        if drip:
            for i in range(len(body)):
                self.wfile.write(body[i:i + 1])
                self.wfile.flush()
                time.sleep(drip)
        else:
            self.wfile.write(body)

    def _json(self, status: int, obj) -> None:
        self._send(status, json.dumps(obj).encode())

    def _body(self) -> bytes:
        n = int(self.headers.get("Content-Length") or 0)
        return self.rfile.read(n) if n else b""

    def _drop(self) -> None:
        self.close_connection = True
        try:
            self.connection.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass

    # -- dispatch ------------------------------------------------------------------

    def do_POST(self) -> None:
        self._route("POST")

    def do_GET(self) -> None:
        self._route("GET")

    def do_PUT(self) -> None:
        self._route("PUT")

    def do_DELETE(self) -> None:
        self._route("DELETE")

    def _route(self, method: str) -> None:
        url = urlsplit(self.path)
        path = url.path
        query = {k: v[0] for k, v in parse_qs(url.query).items()}
        if path == "/_control" and method == "POST":
            return self._control(json.loads(self._body() or b"{}"))
        if path == "/_reset" and method == "POST":
            with self.state.lock:
                self.state.faults, self.state.stats = [], {}
            return self._json(200, {})
        if path == "/_tokens":      # every token handed out: a test checks none leaked
            with self.state.lock:
                return self._json(200, list(self.state.tokens))
        if path == "/_stats":
            with self.state.lock:
                return self._json(200, dict(self.state.stats))
        if not path.startswith(API + "/"):
            return self._json(404, {"error": "not found"})
        parts = [unquote(p) for p in path[len(API) + 1:].split("/")]
        body = self._body() if method in ("POST", "PUT") else b""
        if parts == ["signin"] and method == "POST":
            return self._signin(body)
        glider = parts[2] if len(parts) > 2 else ""
        kind = f"{method} {parts[1] if len(parts) > 1 else parts[0]}"
        self.state.count(glider, kind)
        if method in ("PUT", "DELETE") and len(parts) > 3:
            self.state.count(glider, f"{method} {parts[3]}")      # e.g. "PUT to-glider"
        token = (self.headers.get("Authorization") or "").removeprefix("Bearer ")
        expires = self.state.tokens.get(token)
        if expires is None or time.monotonic() > expires:
            return self._json(401, {"error": "token missing or expired"})
        fault = self.state.fault(glider, f"{kind} {path}", later_page=query.get("page", "0") != "0")
        after = None
        if fault is not None:
            k = fault["kind"]
            if k == "500":
                return self._json(500, {"error": "internal"})
            if k == "429":
                return self._send(429, b"", headers={"x-rate-limit-retry-after-milliseconds":
                                                     str(fault.get("retry_ms", 1000))})
            if k == "empty200":
                return self._send(200, b"", ctype="application/octet-stream")
            if k == "drop_before":
                return self._drop()
            if k == "freeze":
                time.sleep(fault.get("delay_s", 3600))
                return self._drop()
            if k == "slow":
                time.sleep(fault.get("delay_s", 1.0))
            self._drip = float(fault.get("delay_s", 0.2))
            after = k
        try:
            self._api(method, parts, query, body, glider, after)
        except (BrokenPipeError, ConnectionResetError):
            pass

    def _signin(self, body: bytes) -> None:
        self.state.count("", "POST signin")
        try:
            creds = json.loads(body)
        except ValueError:
            return self._json(400, {"error": "bad json"})
        if creds.get("clientId") != self.state.client_id or creds.get("secret") != self.state.secret:
            return self._json(401, {"error": "bad credentials"})
        token = secrets.token_urlsafe(24)
        self.state.tokens[token] = time.monotonic() + self.state.token_ttl_s
        self._json(200, {"token": token})

    def _control(self, knobs: dict) -> None:
        with self.state.lock:
            if "faults" in knobs:
                self.state.faults = list(knobs["faults"])
            if "token_ttl_s" in knobs:
                self.state.token_ttl_s = float(knobs["token_ttl_s"])
                now = time.monotonic()
                self.state.tokens = {t: min(e, now + self.state.token_ttl_s) for t, e in self.state.tokens.items()}
            if "state" in knobs:
                self.state.glider_state.update(knobs["state"])
        self._json(200, {})

    def _folder(self, glider: str, folder: str) -> Path | None:
        if folder not in FOLDERS or "/" in glider or glider in ("", ".", ".."):
            return None
        path = self.state.root / glider / folder
        return path if path.is_dir() else None

    def _api(self, method, parts, query, body, glider, after) -> None:
        kind = parts[1] if len(parts) > 1 else ""
        if method == "GET" and kind == "gliders" and len(parts) == 3:
            if not (self.state.root / glider).is_dir():
                return self._json(404, {"error": "no such glider"})
            gid = sum(glider.encode()) % 1000
            return self._reply(after, 200, json.dumps({"data": {"id": gid, "name": glider, "state":
                                                       self.state.glider_state.get(glider, "disconnected")}}))
        if method == "GET" and kind == "glider-folder-file-listing" and len(parts) == 4:
            return self._listing(glider, parts[3], query, after)
        if method == "GET" and kind == "download-glider-file" and len(parts) == 5:
            folder = self._folder(glider, parts[3])
            f = folder / parts[4] if folder is not None and "/" not in parts[4] else None
            if f is None or not f.is_file():
                return self._json(404, {"error": "no such file"})
            data = f.read_bytes()
            if after == "corrupt":      # a proxy or a disk that changes bytes on the way
                data = data[:-1] + bytes([data[-1] ^ 1]) if data else b"?"
            return self._reply(after, 200, data, ctype="application/octet-stream")
        if method == "PUT" and kind == "upload-glider-files" and len(parts) == 4:
            folder = self._folder(glider, parts[3])
            if folder is None or parts[3] not in UPLOADABLE:
                return self._json(400, {"error": "folder not writable"})
            for name, data in _multipart_files(self.headers.get("Content-Type", ""), body):
                if "/" in name or name in ("", ".", ".."):
                    return self._json(400, {"error": "bad file name"})
                tmp = folder / f".{name}.upload"
                tmp.write_bytes(data)
                os.replace(tmp, folder / name)
            return self._reply(after, 200, b"")
        if method == "DELETE" and kind == "delete-glider-file" and len(parts) == 5:
            folder = self._folder(glider, parts[3])
            if folder is None or parts[3] not in DELETABLE:
                return self._json(400, {"error": "folder not deletable"})
            f = folder / parts[4]
            if not f.is_file():
                return self._json(404, {"error": "no such file"})
            f.unlink()
            return self._reply(after, 200, b"")
        self._json(404, {"error": "no such endpoint"})

    def _reply(self, after, status, body, ctype="application/json") -> None:
        if isinstance(body, str):
            body = body.encode()
        if after == "drop_after":
            return self._drop()
        self._send(status, body, ctype, drip=self._drip if after == "drip" else 0.0)

    def _listing(self, glider, folder_name, query, after) -> None:
        folder = self._folder(glider, folder_name)
        if folder is None:
            return self._json(404, {"error": "no such folder"})
        try:
            page = int(query.get("page", "0"))
        except ValueError:
            return self._json(400, {"error": "bad page"})
        pattern = query.get("filter")
        cutoff = query.get("lastModifiedAfter")
        if cutoff is not None:
            try:
                cutoff_t = datetime.strptime(cutoff, "%Y%m%d%H%M").replace(tzinfo=timezone.utc).timestamp()
            except ValueError:
                return self._json(400, {"error": "bad lastModifiedAfter"})
        if after == "shift_pages" and page > 0:
            (folder / f"aaa_{secrets.token_hex(3)}.log").write_bytes(b"arrived mid-listing\n")
        rows = []
        for entry in sorted(os.scandir(folder), key=lambda e: e.name):
            if not entry.is_file() or entry.name.startswith(".") and entry.name.endswith(".upload"):
                continue
            if pattern and not (fnmatch.fnmatchcase(entry.name, pattern) if any(c in pattern for c in "*?[")
                                else pattern in entry.name):
                continue
            st = entry.stat()
            if cutoff is not None and st.st_mtime // 60 * 60 < cutoff_t:
                continue
            rows.append({"fileName": entry.name, "dateTimeModified": _stamp(st.st_mtime), "fileSize": st.st_size})
        chunk = rows[page * PAGE:(page + 1) * PAGE]
        self._reply(after, 200, json.dumps({"limit": PAGE, "results": chunk}))


def _multipart_files(ctype: str, body: bytes) -> list[tuple[str, bytes]]:
    message = BytesParser(policy=HTTP).parsebytes(b"Content-Type: " + ctype.encode() + b"\r\n\r\n" + body)
    out = []
    for part in message.iter_parts():
        if part.get_param("name", header="content-disposition") == "files":
            out.append((part.get_filename(), part.get_payload(decode=True) or b""))
    return out


class StandIn:
    """The stand-in started in a process of its own: `url`, `control(**knobs)`, `stats()`, `stop()`."""

    def __init__(self, root: Path, client_id: str = "genios-test", secret: str = "s3cret-Value-9f2c",
                 tls: tuple[Path, Path, Path] | None = None):
        """`tls`: (certificate chain, key, CA) PEM files: HTTPS with that certificate."""
        import ssl
        import subprocess

        self.root, self.client_id, self.secret = Path(root), client_id, secret
        self.root.mkdir(parents=True, exist_ok=True)
        extra = ["--cert", str(tls[0]), "--key", str(tls[1])] if tls else []
        self._context = ssl.create_default_context(cafile=str(tls[2])) if tls else None
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tests.sfmc_server", str(self.root), "--client-id", client_id, "--secret", secret,
             *extra], cwd=str(Path(__file__).resolve().parent.parent), stdout=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("listening on "):
            self.proc.kill()
            raise RuntimeError(f"the SFMC stand-in did not start: {line!r}")
        self.port = int(line.split()[-1])
        self.base = f"{'https' if tls else 'http'}://127.0.0.1:{self.port}"
        self.url = self.base + API

    def glider(self, name: str) -> Path:
        for folder in FOLDERS:
            (self.root / name / folder).mkdir(parents=True, exist_ok=True)
        return self.root / name

    def _post(self, path: str, obj) -> dict:
        import urllib.request

        req = urllib.request.Request(self.base + path, data=json.dumps(obj).encode(), method="POST",
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=10, context=self._context) as r:
            return json.loads(r.read() or b"{}")

    def control(self, **knobs) -> None:
        self._post("/_control", knobs)

    def reset(self) -> None:
        self._post("/_reset", {})

    def stats(self) -> dict[str, int]:
        import urllib.request

        with urllib.request.urlopen(self.base + "/_stats", timeout=10, context=self._context) as r:
            return json.loads(r.read())

    def tokens(self) -> list[str]:
        import urllib.request

        with urllib.request.urlopen(self.base + "/_tokens", timeout=10, context=self._context) as r:
            return json.loads(r.read())

    def listings(self, glider: str) -> int:
        return self.stats().get(f"{glider} GET glider-folder-file-listing", 0)

    def count(self, glider: str, kind: str) -> int:
        return self.stats().get(f"{glider} {kind}", 0)

    def stop(self) -> None:
        self.proc.kill()
        self.proc.wait(timeout=10)
        self.proc.stdout.close()


def main(argv=None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("root", type=Path)
    p.add_argument("--client-id", required=True)
    p.add_argument("--secret", required=True)
    p.add_argument("--port", type=int, default=0)
    p.add_argument("--cert", help="a PEM certificate chain: serve HTTPS")
    p.add_argument("--key", help="its PEM private key")
    args = p.parse_args(argv)
    Handler.state = State(args.root, args.client_id, args.secret)
    server = ThreadingHTTPServer(("127.0.0.1", args.port), Handler)
    server.daemon_threads = True
    if args.cert:
        import ssl

        context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        context.load_cert_chain(args.cert, args.key)
        server.socket = context.wrap_socket(server.socket, server_side=True)
    print(f"listening on {server.server_address[1]}", flush=True)
    server.serve_forever(poll_interval=0.1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
