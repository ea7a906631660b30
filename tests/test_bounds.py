"""Bounds on what a person gives the CLI: numbers range-checked where argparse reads them, files
read with a cap (``/dev/zero`` is refused, not read whole) and a nesting limit, paths checked
before use, empty questions refused: each a one-line error and exit 2, no traceback."""

from __future__ import annotations

import pytest

from bt_robot import cli


def _refused(capsys, argv, needle):
    try:
        rc = cli.main(argv)
    except SystemExit as exc:  # argparse's own refusal
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err and needle in err, err
    return err


@pytest.mark.parametrize("argv, needle", [
    (["run", "--seed", "-1"], "--seed: -1 is out of range: give 0 to 4,294,967,295"),
    (["run", "--seed", str(2**70)], "out of range"),
    (["run", "--pace", "nan"], "--pace: nan is out of range"),
    (["run", "--pace", "1e9"], "--pace: 1e9 is out of range"),
    (["run", "--pace", "-1"], "--pace: -1 is out of range"),
    (["sparql", ".", "--timeout", "inf", "ASK {}"], "--timeout: inf is out of range"),
    (["sparql", ".", "--timeout", "1e12", "ASK {}"], "--timeout: 1e12 is out of range"),
    (["check", ".", "--limit", "-1"], "--limit: -1 is out of range"),
    (["view", "--exit-after", "nan"], "--exit-after: nan is out of range"),
    (["fleet", "--homes", "2", "--server", "http://", "--run-dir", "d"], "give an http(s):// URL with a host"),
    (["fleet", "--homes", "2", "--server", "http://127.0.0.1:70000/q", "--run-dir", "d"], "Port out of range"),
])
def test_numbers_and_addresses_out_of_range(capsys, argv, needle):
    _refused(capsys, argv, needle)


def test_too_many_homes_is_capped_with_a_message(capsys, tmp_path):
    for homes in ("60", "1000"):
        _refused(capsys, ["fleet", "--homes", homes, "--serve", "--run-dir", str(tmp_path / "f")], "at most 32 homes")
    assert not (tmp_path / "f").exists()


def test_endless_and_deep_files_are_refused(capsys, tmp_path):
    _refused(capsys, ["run", "--config", "/dev/zero"], "at most 1,048,576 are read")
    _refused(capsys, ["scene", "check", "/dev/zero"], "a scene file may have at most")
    _refused(capsys, ["run", "--scene", "/dev/zero", "--run-dir", str(tmp_path / "r")], "a scene file may have at most")
    deep_toml = tmp_path / "deep.toml"
    deep_toml.write_text("[run]\nx = " + "[" * 20000 + "]" * 20000 + "\n")
    _refused(capsys, ["run", "--config", str(deep_toml)], "nests tables or lists too deeply")
    deep_yaml = tmp_path / "deep.yaml"
    deep_yaml.write_text("rooms: " + "[" * 20000 + "]" * 20000 + "\n")
    _refused(capsys, ["scene", "check", str(deep_yaml)], "nests mappings or lists too deeply")


def test_paths_are_checked_before_use(capsys, tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    _refused(capsys, ["run", "--run-dir", str(afile), "--scene", "small"], "a file, not a directory")
    _refused(capsys, ["run", "--run-dir", str(afile / "r"), "--scene", "small"], "is a file, so the run directory")
    _refused(capsys, ["run", "--run-dir", str(tmp_path / ("x" * 300)), "--scene", "small"], "shorter name")
    _refused(capsys, ["run", "--resume", str(tmp_path / ("x" * 300))], "cannot be read")
    _refused(capsys, ["scene", "generate", "-o", str(tmp_path)], "a directory; give a file name")
    garbage = tmp_path / "pooled.jsonl"
    garbage.write_bytes(b"\xff\xfe\x00\x81garbage")
    _refused(capsys, ["run", "--pooled", str(garbage), "--run-dir", str(tmp_path / "p")], "--pooled")
    _refused(capsys, ["run", "--pooled", str(tmp_path), "--run-dir", str(tmp_path / "p")], "is a directory")
    assert not (tmp_path / "p").exists()  # refused before the run made anything


def test_an_empty_question_is_refused(capsys):
    for text in ("", "   ", "\t"):
        _refused(capsys, ["ask", text], "an empty question")


def test_a_byte_order_mark_is_not_part_of_the_first_head(tmp_path):
    from bt_robot.tsv import read_tsv

    path = tmp_path / "t.tsv"
    path.write_bytes("\ufeffmug.o\tObjInRoom\tkitchen.r\n".encode())
    assert read_tsv(path)[0][1][0] == "mug.o"


@pytest.mark.parametrize("name", ["<img src=x>", "küche_1", "a b"])
def test_scene_check_refuses_the_names_a_run_refuses(capsys, tmp_path, name):
    from bt_robot.world import SMALL_SCENE

    scene = tmp_path / "s.yaml"
    scene.write_text(SMALL_SCENE.read_text().replace("name: kitchen_1", f'name: "{name}"', 1))
    _refused(capsys, ["scene", "check", str(scene)], "is not a usable name")
