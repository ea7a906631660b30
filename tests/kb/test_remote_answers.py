"""An endpoint's answers are read through a byte cap before any parser sees them, and an answer
that is no SPARQL result of a bt-robot KB is a one-line error: checked against a tiny HTTP server
on 127.0.0.1 answering a body that never ends, 400,000 rows, or a web page."""

from __future__ import annotations

import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from bt_robot import cli
from bt_robot.errors import UserError
from bt_robot.kb import remote
from bt_robot.kb.endpoint import CappedEndpointStore

ROWS = 400_000


def _rows_body() -> bytes:
    rows = ",".join('{"s":{"type":"uri","value":"urn:x%d"}}' % i for i in range(ROWS))
    return ('{"head":{"vars":["s"]},"results":{"bindings":[' + rows + "]}}").encode()


class _Handler(BaseHTTPRequestHandler):
    mode = "endless"
    rows = b""

    def do_GET(self):  # noqa: N802
        query = self.path + (self.rfile.read(int(self.headers.get("Content-Length") or 0)).decode("utf-8", "replace"))
        if self.mode == "endless":
            self.send_response(200)
            self.send_header("Content-Type", "application/sparql-results+json")
            self.end_headers()
            try:
                chunk = b'{"head":{"vars":["s"]},"results":{"bindings":[' + b" " * (1 << 20)
                while True:  # no Content-Length, no end: only the reader's cap stops it
                    self.wfile.write(chunk)
            except OSError:
                return
        if self.mode == "html":
            body, ctype = b"<html><body>a web page</body></html>", "text/html"
        elif self.mode == "rows" and "currentSession" in query:  # a bt-robot KB with no session yet
            body, ctype = json.dumps({"head": {"vars": ["n"]}, "results": {"bindings": []}}).encode(), \
                "application/sparql-results+json"
        else:
            body, ctype = self.rows, "application/sparql-results+json"
        self.send_response(200)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    do_POST = do_GET

    def log_message(self, *args):
        pass


@pytest.fixture
def endpoint():
    servers = []

    def start(mode: str) -> str:
        handler = type(f"H_{mode}", (_Handler,), {"mode": mode, "rows": _rows_body() if mode != "endless" else b""})
        server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        return f"http://127.0.0.1:{server.server_port}/query"

    yield start
    for server in servers:
        server.shutdown()
        server.server_close()


def _one_line(capsys, argv) -> str:
    rc = cli.main(argv)
    captured = capsys.readouterr()
    assert rc == 2, captured
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    return lines[0]


def test_an_answer_that_never_ends_is_refused_at_the_cap(endpoint, capsys, monkeypatch):
    monkeypatch.setattr(CappedEndpointStore, "max_bytes", 4 << 20)
    url = endpoint("endless")
    line = _one_line(capsys, ["sparql", url, "--timeout", "20", "SELECT * WHERE { ?s ?p ?o }"])
    assert url in line and "longer than 4,194,304 bytes" in line, line


def test_the_projects_own_http_client_caps_answers_too(endpoint, monkeypatch):
    monkeypatch.setattr(remote, "RESPONSE_BYTES", 4 << 20)
    monkeypatch.setattr(remote.read_response, "__defaults__", (4 << 20,))
    http = remote.SparqlHttp(endpoint("endless"), "http://127.0.0.1:9/update", timeout=20)
    with pytest.raises(UserError, match="longer than 4,194,304 bytes"):
        http.select("SELECT * WHERE { ?s ?p ?o }")


def test_an_endpoint_answering_every_query_with_400k_rows_is_one_line(endpoint, capsys):
    # the KB's own first read (its current session) gets the rows too: that is no bt-robot KB
    url = endpoint("rows_always")
    line = _one_line(capsys, ["sparql", url, "--timeout", "60", "SELECT * WHERE { ?s ?p ?o }"])
    assert "not a whole number: is this a bt-robot knowledge base?" in line, line


def test_an_endpoint_answering_html_is_one_line(endpoint, capsys):
    line = _one_line(capsys, ["sparql", endpoint("html"), "--timeout", "5", "ASK { ?s ?p ?o }"])
    assert "not SPARQL results" in line, line


def test_400k_rows_from_a_bt_robot_endpoint_print_the_first_max_rows_and_say_so(endpoint, capsys):
    url = endpoint("rows")
    rc = cli.main(["sparql", url, "--timeout", "60", "--max-rows", "5", "--format", "csv", "SELECT * WHERE { ?s ?p ?o }"])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert captured.out.splitlines()[1:] == [f"urn:x{i}" for i in range(5)], captured.out[:300]
    assert "Traceback" not in captured.err and "stopped" in captured.err, captured.err
