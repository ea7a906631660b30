"""A probe of hostile and careless inputs against the CLI surfaces of issue 22 (SPARQL, files,
numbers, paths, damaged run directories, endpoints, the page's query box), each run as a real
``bt-robot`` process, and each result classified:

* handled: exit 2 (or 1 where a check finds problems) with a one-line error and no traceback;
* traceback: a Python traceback on stderr;
* crash: the process ended by a signal (a segfault);
* hang: still running at the case's time limit (killed);
* accepted: exit 0 where the input should have been refused (silent acceptance).

Prints one line per case and the counts. Usage::

    PYTHONPATH=$PWD python bench/bench_probe.py [--only SUBSTRING]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

CLI = [sys.executable, "-m", "bt_robot.cli"]
NEST = 3000


def nested(depth: int, prefix: str = "") -> str:
    """A group nested ``depth`` deep, behind ``prefix``."""
    return "SELECT * WHERE { " + prefix + "{ " * depth + "?s ?p ?o " + "} " * depth + "}"


def sparql_cases(run: Path, port: int) -> list[tuple[str, list[str], bool]]:
    """(name, argv, should_refuse) for SPARQL someone types."""
    service = f"SERVICE <http://127.0.0.1:{port}/sparql> {{ ?s ?p ?o }}"
    texts = {
        "deep group": nested(NEST),
        "deep group behind bt:a\\'": nested(NEST, "?s bt:a\\' ?o . "),
        "deep FILTER": "SELECT * WHERE { FILTER(" + "(" * 20000 + "1" + ")" * 20000 + ") }",
        "deep FILTER behind <": "SELECT * WHERE { FILTER((?x<" + "(" * 3000 + "1" + ")" * 3000 + ">0)) }",
        "deep blank nodes": "SELECT * WHERE { ?s ?p " + "[ ?p " * 3000 + "1" + " ]" * 3000 + " }",
        "SERVICE": f"SELECT * WHERE {{ {service} }}",
        "SERVICE behind bt:a\\'": f"SELECT * WHERE {{ ?s bt:a\\' ?o . {service} }}",
        "SERVICE behind FILTER <": f"SELECT * WHERE {{ FILTER(?a<?b) {service} }}",
        "service lower case": f"select * where {{ service silent <http://127.0.0.1:{port}/x> {{ ?s ?p ?o }} }}",
        "SERVICE after a comment": f"SELECT * WHERE {{ # }}\n {service} }}",
        "LOAD file": "LOAD <file:///etc/hostname> INTO GRAPH <urn:x>",
        "LOAD http": f"LOAD <http://127.0.0.1:{port}/x.ttl>",
        "LOAD after an insert": "INSERT DATA { GRAPH <urn:g> { <urn:a> <urn:p> 'x' } } ; LOAD <file:///etc/hostname>",
        "NUL": "SELECT * WHERE { ?s ?p ?o }\x00",
        "too long": "SELECT * WHERE { ?s ?p ?o } #" + "x" * 70000,
        "typo": "SELEC ?s WHERE { ?s ?p ?o }",
        "update without --write": "DROP ALL",
        "unclosed string": "SELECT * WHERE { BIND('abc AS ?x) }",
        "empty": "",
    }
    out = []
    for i, (name, text) in enumerate(texts.items()):
        write = ["--write"] if name.startswith("LOAD") else []
        if "\x00" in text:  # a NUL cannot be an argument: the text comes in a file (-f)
            path = run.parent / f"query_{i}.rq"
            path.write_text(text)
            out.append((f"sparql: {name}", ["sparql", str(run), *write, "-f", str(path)], True))
        else:
            out.append((f"sparql: {name}", ["sparql", str(run), *write, "--", text], True))
    return out


def number_cases(tmp: Path) -> list[tuple[str, list[str], bool]]:
    """Numbers and addresses out of range."""
    return [(f"number: {' '.join(a)}", a, True) for a in (
        ["run", "--seed", "-1"], ["run", "--seed", str(2**70)], ["run", "--pace", "-1"], ["run", "--pace", "nan"],
        ["run", "--pace", "1e9"], ["sparql", str(tmp), "--timeout", "inf", "ASK {}"],
        ["sparql", str(tmp), "--timeout", "1e12", "ASK {}"], ["check", str(tmp), "--limit", "-1"],
        ["view", "--exit-after", "nan"], ["fleet", "--homes", "60", "--serve", "--run-dir", str(tmp / "f60")],
        ["fleet", "--homes", "1000", "--serve", "--run-dir", str(tmp / "f1000")],
        ["fleet", "--homes", "2", "--server", "http://", "--run-dir", str(tmp / "f")],
        ["fleet", "--homes", "2", "--server", "http://127.0.0.1:70000/q", "--run-dir", str(tmp / "f")],
        ["run", "--port", "70000", "--view"], ["run", "--sessions", "0"], ["sparql", str(tmp), "--max-rows", "0", "ASK {}"],
    )]


def file_cases(tmp: Path) -> list[tuple[str, list[str], bool]]:
    """Endless, deep, binary and misplaced files and paths."""
    (tmp / "deep.toml").write_text("[run]\nx = " + "[" * 50000 + "]" * 50000 + "\n")
    (tmp / "deep.yaml").write_text("rooms: " + "[" * 50000 + "]" * 50000 + "\n")
    (tmp / "deep_block.yaml").write_text("".join(" " * i + "a:\n" for i in range(3000)))
    (tmp / "binary").write_bytes(os.urandom(4096))
    (tmp / "afile").write_text("x")
    (tmp / "ro").mkdir(exist_ok=True)
    return [(f"file: {name}", argv, True) for name, argv in (
        ("run --config /dev/zero", ["run", "--config", "/dev/zero"]),
        ("scene check /dev/zero", ["scene", "check", "/dev/zero"]),
        ("run --scene /dev/zero", ["run", "--scene", "/dev/zero", "--run-dir", str(tmp / "z")]),
        ("deep TOML", ["run", "--config", str(tmp / "deep.toml")]),
        ("deep YAML (flow)", ["scene", "check", str(tmp / "deep.yaml")]),
        ("deep YAML (block)", ["scene", "check", str(tmp / "deep_block.yaml")]),
        ("binary config", ["run", "--config", str(tmp / "binary")]),
        ("binary scene", ["scene", "check", str(tmp / "binary")]),
        ("binary --pooled", ["run", "--pooled", str(tmp / "binary"), "--run-dir", str(tmp / "p1"), "--scene", "small"]),
        ("directory --pooled", ["run", "--pooled", str(tmp), "--run-dir", str(tmp / "p2"), "--scene", "small"]),
        ("--run-dir a file", ["run", "--run-dir", str(tmp / "afile"), "--scene", "small"]),
        ("--run-dir under a file", ["run", "--run-dir", str(tmp / "afile" / "r"), "--scene", "small"]),
        ("--run-dir too long", ["run", "--run-dir", str(tmp / ("x" * 300)), "--scene", "small"]),
        ("--resume too long", ["run", "--resume", str(tmp / ("x" * 300))]),
        ("scene generate -o a directory", ["scene", "generate", "-o", str(tmp)]),
        ("sparql -f binary", ["sparql", str(tmp), "-f", str(tmp / "binary")]),
        ("sparql -f /dev/zero", ["sparql", str(tmp), "-f", "/dev/zero"]),
        ("train --model-dir a file", ["train", "--train", str(tmp / "never.tsv"), "--model-dir", str(tmp / "afile")]),
        ("train --model-dir unwritable", ["train", "--train", str(tmp / "never.tsv"), "--model-dir", "/sys/bt-model"]),
        ("ask an empty question", ["ask", ""]),
        ("ask spaces", ["ask", "   "]),
    )]


def damaged_cases(base: Path, tmp: Path) -> list[tuple[str, list[str], bool]]:
    """Copies of a real run directory, each damaged one way, then resumed."""
    out = []

    def copy(name: str) -> Path:
        d = tmp / f"damaged_{name}"
        shutil.copytree(base, d)
        return d

    d = copy("log")
    log = max((d / "kb" / "oxigraph").glob("*.log"), key=lambda p: p.stat().st_size)
    os.truncate(log, log.stat().st_size // 2)
    out.append(("damaged: store log cut in half", ["run", "--resume", str(d), "--no-render", "--max-ticks", "50"], True))
    for kind in ("sst", "MANIFEST"):
        d = copy(kind)
        target = next(p for p in (d / "kb" / "oxigraph").iterdir() if kind in p.name)
        with open(target, "r+b") as fh:
            fh.seek(min(40, target.stat().st_size // 2))
            fh.write(os.urandom(200))
        out.append((f"damaged: random bytes in {kind}", ["run", "--resume", str(d), "--no-render", "--max-ticks", "50"], True))
        out.append((f"damaged: check with random bytes in {kind}", ["check", str(d)], True))
    d = copy("scene")
    cfg = d / "config.toml"
    cfg.write_text(cfg.read_text().replace('scene = "small"', 'scene = "default"'))
    out.append(("damaged: config.toml edited to another scene", ["run", "--resume", str(d), "--no-render"], True))
    d = copy("session")
    rec = json.loads((d / "sessions.jsonl").read_text().splitlines()[0])
    with open(d / "sessions.jsonl", "a") as fh:
        fh.write(json.dumps({**rec, "session": 1}) + "\n")
    out.append(("damaged: a recorded session without its checkpoint", ["run", "--resume", str(d), "--no-render"], True))
    return out


class _Endpoint(BaseHTTPRequestHandler):
    mode = "silent"
    release = threading.Event()

    def do_GET(self):  # noqa: N802
        if self.mode == "silent":
            self.release.wait(60)
            return
        if self.mode == "endless":  # a body that never ends: only the reader's cap stops it
            self.send_response(200)
            self.send_header("Content-Type", "application/sparql-results+json")
            self.end_headers()
            try:
                while True:
                    self.wfile.write(b" " * (1 << 20))
            except OSError:
                return
        body, ctype = b"<html><body>a web page</body></html>", "text/html"
        if self.mode == "400k rows":  # every query, the KB's own first read too
            rows = ",".join('{"s":{"type":"uri","value":"urn:x%d"}}' % i for i in range(400_000))
            body, ctype = ('{"head":{"vars":["s"]},"results":{"bindings":[' + rows + "]}}").encode(), \
                "application/sparql-results+json"
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    do_POST = do_GET

    def log_message(self, *a):
        pass


def endpoint_cases() -> tuple[list[tuple[str, list[str], bool, float]], list[ThreadingHTTPServer]]:
    """A silent endpoint (with --timeout 3: must end within the limit), one answering HTML, one whose
    answer never ends, one answering every query with 400,000 rows."""
    servers, out = [], []
    for mode in ("silent", "html", "endless", "400k rows"):
        handler = type(f"E_{mode}", (_Endpoint,), {"mode": mode})
        server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        url = f"http://127.0.0.1:{server.server_port}/query"
        out.append((f"endpoint: {mode}", ["sparql", url, "--timeout", "3" if mode == "silent" else "60",
                                          "ASK { ?s ?p ?o }"], True, 10.0 if mode == "silent" else 120.0))
    return out, servers


def page_cases(base: Path, tmp: Path) -> list[tuple[str, str]]:
    """Texts typed into the page's SPARQL box (run through PageQueries on a real KB)."""
    return [(name, text) for name, argv, _ in sparql_cases(base, 9)
            for text in [Path(argv[-1]).read_text() if argv[-2] == "-f" else argv[-1]]
            if not name.startswith("sparql: LOAD")]


def page_frames_case(seconds: float = 40.0) -> tuple[str, subprocess.CompletedProcess | None]:
    """``bt-robot view --demo`` as a process, sent 6 garbage websocket frames on 127.0.0.1: its
    log must hold no traceback, and the page must still answer after them (exit 0 = it did)."""
    import asyncio
    import socket
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen(CLI + ["view", "--demo", "--port", str(port), "--exit-after", "25"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    up = False
    for _ in range(100):
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=1).close()
            up = True
            break
        except OSError:
            time.sleep(0.2)

    async def send() -> None:
        import viser
        from websockets.asyncio.client import connect

        for frame in (b"\x00garbage", os.urandom(512), "a text frame", b"\x93\x01\x02\x03",
                      b"\x82\xa4type\xa3bad\xa1x\x01", b"\x81\xa4type\xb0GuiUpdateMessage"):
            async with connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                               max_size=None, open_timeout=5) as ws:
                await ws.send(frame)
                try:
                    while True:
                        await asyncio.wait_for(ws.recv(), 5)
                except Exception:
                    pass

    still_up = False
    if up:
        asyncio.run(send())
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5).close()
            still_up = True
        except OSError:
            pass
    try:
        out, err = proc.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:
        proc.kill()
        return "page: garbage websocket frames", None
    code = 0 if still_up and proc.returncode == 0 else (proc.returncode or 1)
    return "page: garbage websocket frames", subprocess.CompletedProcess(proc.args, code, out, err)


def classify(proc: subprocess.CompletedProcess | None, should_refuse: bool) -> str:
    """handled / traceback / crash / hang / accepted."""
    if proc is None:
        return "hang"
    if proc.returncode < 0:
        return f"crash ({signal.Signals(-proc.returncode).name})"
    if "Traceback (most recent call last)" in proc.stderr:
        return "traceback"
    if proc.returncode == 0 and should_refuse:
        return "accepted"
    return "handled"


def run_case(argv: list[str], seconds: float) -> subprocess.CompletedProcess | None:
    """One CLI process; None when it outlived ``seconds`` (killed)."""
    try:
        return subprocess.run(CLI + argv, capture_output=True, text=True, timeout=seconds, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return None


def main() -> int:
    """Runs the probe; prints each case and the counts."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="run only the cases whose name holds this")
    ap.add_argument("--seconds", type=float, default=60.0, help="a case's time limit (default 60)")
    ap.add_argument("--no-page", action="store_true",
                    help="skip the page's query box (run in this process: a query that crashes it ends the probe)")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bt-probe-"))
    counts: dict[str, int] = {}
    try:
        base = tmp / "run"
        made = subprocess.run(CLI + ["run", "--no-render", "--scene", "small", "--sessions", "1", "--seed", "3",
                                     "--max-ticks", "400", "--run-dir", str(base)], capture_output=True, text=True,
                              timeout=900)
        assert made.returncode in (0, 3), made.stderr[-2000:]
        endpoint, servers = endpoint_cases()
        cases = [(n, a, r, args.seconds) for n, a, r in
                 sparql_cases(base, 8) + number_cases(tmp) + file_cases(tmp) + damaged_cases(base, tmp)] + endpoint
        for name, argv, refuse, seconds in cases:
            if args.only not in name:
                continue
            t0 = time.monotonic()
            proc = run_case(argv, seconds)
            kind = classify(proc, refuse)
            if name == "endpoint: silent" and kind == "handled" and time.monotonic() - t0 > 8.0:
                kind = "hang"  # --timeout 3 was not honoured
            counts[kind.split(" ")[0]] = counts.get(kind.split(" ")[0], 0) + 1
            last = (proc.stderr.strip().splitlines() or [""])[-1][:110] if proc is not None else ""
            print(f"{kind:10s} {time.monotonic() - t0:5.1f} s  {name}: {last}", flush=True)
        if args.only in "page: garbage websocket frames":
            t0 = time.monotonic()
            name, proc = page_frames_case()
            kind = classify(proc, False)
            if proc is not None and proc.returncode != 0 and kind == "handled":
                kind = "crash (the page went down)"
            counts[kind.split(" ")[0]] = counts.get(kind.split(" ")[0], 0) + 1
            last = (proc.stderr.strip().splitlines() or [""])[-1][:110] if proc is not None else ""
            print(f"{kind:10s} {time.monotonic() - t0:5.1f} s  {name}: {last}", flush=True)
        for server in servers:
            _Endpoint.release.set()
            server.shutdown()
        if not args.no_page:
            from bt_robot.kb import KnowledgeBase
            from bt_robot.kb.safety import PageQueries

            with KnowledgeBase.open(base / "kb", create=False) as kb:
                page = PageQueries(kb, seconds=10)
                for name, text in page_cases(base, tmp):
                    t0 = time.monotonic()
                    answer = page(text)
                    kind = "handled" if answer.startswith("error: ") or name.endswith("typo") else "accepted"
                    counts[kind] = counts.get(kind, 0) + 1
                    print(f"{kind:10s} {time.monotonic() - t0:5.1f} s  page {name}: {answer[:100]!r}", flush=True)
                page.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    total = sum(counts.values())
    print("counts: " + ", ".join(f"{k} {counts.get(k, 0)}" for k in ("handled", "traceback", "crash", "hang", "accepted"))
          + f" (of {total})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
