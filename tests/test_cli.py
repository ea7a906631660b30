import subprocess
import sys

from bt_robot import cli, commands


def test_help_lists_every_subcommand_with_one_line():
    parser = cli.build_parser()
    text = parser.format_help()
    names = [m.NAME for m in cli._command_modules()]
    for name in names:
        assert name in text


def test_console_script_help_runs():
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    assert "commands" in out.stdout


def test_commands_package_documents_the_contract():
    assert "run(args)" in (commands.__doc__ or "")
