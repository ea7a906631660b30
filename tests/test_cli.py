import subprocess
import sys

from bt_robot import cli, commands

EXPECTED = {"run", "fleet", "ask", "sparql", "report", "check", "train", "experiment", "scene", "view"}


def test_help_lists_every_subcommand_with_one_line():
    parser = cli.build_parser()
    text = parser.format_help()
    mods = cli._command_modules()
    assert {m.NAME for m in mods} == EXPECTED
    for m in mods:
        assert "\n" not in m.HELP.strip()
        assert m.HELP.split()[0] in text  # its one line is in the help


def test_console_script_help_runs():
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    assert "commands" in out.stdout


def test_every_command_module_keeps_the_contract():
    for m in cli._command_modules():
        assert callable(m.add_arguments) and callable(m.run), m.NAME
    assert commands.ORDER[0] == "run"


def test_ask_reads_the_run_time_from_the_end_of_a_long_robot_log(tmp_path):
    import json

    from bt_robot.commands.ask import run_time

    lines = [json.dumps({"sim_time": f"2026-01-05T08:{i // 60 % 60:02d}:{i % 60:02d}+00:00", "pad": "x" * 50})
             for i in range(3000)]
    (tmp_path / "robot.jsonl").write_text("\n".join(lines) + "\n")
    assert run_time(tmp_path, None).isoformat() == "2026-01-05T08:49:59+00:00"  # the last line's time



_PROBE = """
import sys
from bt_robot.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
heavy = {m.split('.')[0] for m in sys.modules} & {'torch', 'sapien', 'viser', 'py_trees', 'numpy', 'rdflib'}
print('HEAVY=' + ','.join(sorted(heavy)))
"""


def _heavy(*args: str) -> set[str]:
    """The heavy libraries a ``bt-robot ARGS`` process imported."""
    out = subprocess.run([sys.executable, "-c", _PROBE, *args], capture_output=True, text=True)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("HEAVY=")]
    assert line, out.stderr
    return {m for m in line[-1][len("HEAVY="):].split(",") if m}


def test_help_and_commands_that_neither_train_nor_render_import_no_torch_sapien_or_viser():
    assert _heavy("--help") == set()  # the commands' options are not built for the top-level help
    assert _heavy("run", "--help") <= {"py_trees", "numpy"}  # its conditions and kinds of human
    for args in (("sparql", "--help"), ("check", "--help"), ("ask", "--help"), ("scene", "check", "small")):
        assert not _heavy(*args) & {"torch", "sapien", "viser", "py_trees"}, args


def test_the_command_is_found_past_the_top_level_options():
    assert cli.command_in(["--log-level", "run", "check", "x"], ["run", "check"]) == "check"
    assert cli.command_in(["-v", "sparql", "RUN", "run"], ["run", "sparql"]) == "sparql"
    assert cli.command_in(["--help"], ["run"]) is None and cli.command_in(["nosuch"], ["run"]) is None


_EXIT_PROBE = """
import atexit, sys, threading, time
from bt_robot.cli import exit_now
atexit.register(lambda: open(sys.argv[1], "w").write("exit handlers ran"))
sys.stdout.write("to stdout")  # held in stdout's buffer (a pipe, no newline): exit_now must flush it
if sys.argv[2] == "thread":  # a non-daemon thread still at work: its output is waited for
    threading.Thread(target=lambda: (time.sleep(0.5), print("thread done"))).start()
exit_now(4)
"""


def test_the_fast_exit_runs_the_exit_handlers_flushes_the_output_and_waits_for_threads(tmp_path):
    import os

    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # stdout buffered, as by default
    for mode in ("plain", "thread"):
        mark = tmp_path / f"atexit-{mode}"
        out = subprocess.run([sys.executable, "-c", _EXIT_PROBE, str(mark), mode], capture_output=True, text=True,
                             env=env)
        assert out.returncode == 4, out.stderr
        assert out.stdout.startswith("to stdout")
        assert mark.read_text() == "exit handlers ran"
        assert out.stdout.endswith("thread done\n") == (mode == "thread")


def test_python_m_bt_robot_cli_exits_with_the_commands_code():
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "check", "/nonexistent-run"], capture_output=True,
                         text=True)  # a UserError: main returns 2, and the one line is on stderr
    assert out.returncode == 2 and out.stderr.startswith("bt-robot check: error: /nonexistent-run: not a run directory")
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("bt-robot ")


def test_under_cprofile_the_profile_is_still_written(tmp_path):
    prof = tmp_path / "check.prof"
    out = subprocess.run([sys.executable, "-m", "cProfile", "-o", str(prof), "-m", "bt_robot.cli", "check",
                          "/nonexistent-run"], capture_output=True, text=True)
    assert "not a run directory" in out.stderr  # the command ran (cProfile itself exits 0 after a SystemExit)
    assert prof.is_file() and prof.stat().st_size > 0
