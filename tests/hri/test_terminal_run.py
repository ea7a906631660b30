"""A real run with a person at the terminal (answers through a pipe) who types what no answer is."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

ANSWERS = b"no\n\n\x1b[31m\x00\nqwzx vbnm\nno\n\xe2\x80\xaeoN\nSELECT * WHERE { ?s ?p ?o }\n<script>alert(1)</script>\n\xff\xfe\n"


def test_a_terminal_run_goes_on_through_answers_it_cannot_read(tmp_path):
    run = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "bt_robot.cli", "run", "--human", "terminal", "--scene", "small",
                        "--sessions", "1", "--no-render", "--max-ticks", "2500", "--relation-rule", "least_known",
                        "--run-dir", str(run)],  # the guess first: its "no" and what follows are scripted
                       input=ANSWERS, capture_output=True, timeout=300, env={**os.environ, "PYTHONIOENCODING": "utf-8"})
    out, err = p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace")
    assert p.returncode == 3, err[-2000:]  # stopped before its sessions ended (resumable), not by an answer
    assert "Traceback" not in err and "error" not in err, err[-2000:]
    # the pipe's end: nobody is left to answer, so the run stops there instead of waiting to --max-ticks
    assert "nobody is left to answer (the input ended)" in out + err
    assert int(re.search(r"done: (\d+) ticks", out).group(1)) < 2500
    qa = [json.loads(line) for line in (run / "qa.jsonl").read_text().splitlines()]
    outcomes = [q["outcome"] for q in qa]
    assert outcomes[:3] == ["rejected", "unparsed", "unparsed"]  # the empty line, asked again, then moved on
    assert qa[2]["question"].startswith("Sorry, I did not get that. ")
    assert "robot> Sorry, I did not get that. " in out
    check = [q for q in qa if re.fullmatch(r"Is a qwzxvbnm an? \w+\?", q["question"])]
    assert check and check[0]["answer"] == "no"  # the unknown word was checked back, and refused
    facts = (run / "facts.jsonl").read_text()
    assert "qwzxvbnm" not in facts  # no entity, no fact of it
    assert outcomes.count("unparsed") >= 4
    assert all("\x1b" not in q["answer"] and "\x00" not in q["answer"] for q in qa if q["answer"])
