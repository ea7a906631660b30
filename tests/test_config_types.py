"""Config values of the wrong type, checked in one place from the dataclasses' annotations, and
what `run --resume` does with flags and with a run whose knowledge base is gone."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import tomllib

import pytest

from bt_robot.cli import build_parser, main
from bt_robot.config import RunConfig, check_types, load_config
from bt_robot.errors import UserError


@pytest.mark.parametrize("toml, expected", [
    ('[run]\nsessions = "six"\n', 'run.sessions = \'six\' is a string; expected an integer, e.g. sessions = 6'),
    ('[run]\ntick_seconds = "fast"\n', "run.tick_seconds = 'fast' is a string; expected a number"),
    ('[run]\nseed = "abc"\n', "run.seed = 'abc' is a string; expected an integer"),
    ('[run]\nhuman_delay = 5\n', "run.human_delay = 5 is an integer; expected an array of 2 numbers"),
    ('[run]\nscene = 42\n', "run.scene = 42 is an integer; expected a string"),
    ('[run]\nprior_share = "half"\n', "run.prior_share = 'half' is a string; expected a number"),
    ('[run]\nsessions = 1.7\n', "run.sessions = 1.7 is a number; expected an integer"),
    ('[run]\ntick_seconds = nan\n', "run.tick_seconds = nan is a number (not finite)"),
    ('[run]\nanswer_timeout = inf\n', "run.answer_timeout = inf is a number (not finite)"),
    ('[run]\nhuman_closed_world = 1\n', "run.human_closed_world = 1 is an integer; expected true or false"),
    ('[world]\nrender = "no"\n', "world.render = 'no' is a string; expected true or false"),
    ('[world.battery]\ncapacity_wh = "full"\n', "world.battery.capacity_wh = 'full' is a string; expected a number"),
    ('[kge]\ndim = "big"\n', "kge.dim = 'big' is a string; expected an integer"),
    ('run = 5\n', "run = 5 is an integer; expected a table [run]"),
    ('world = "x"\n', "world = 'x' is a string; expected a table [world]"),
])
def test_a_value_of_the_wrong_type_names_file_key_and_type(tmp_path, capsys, toml, expected):
    cfg = tmp_path / "run.toml"
    cfg.write_text(toml)
    run_dir = tmp_path / "run"
    assert main(["run", "--config", str(cfg), "--run-dir", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert expected in err, err
    assert str(cfg) in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not run_dir.exists()


def test_a_file_that_is_not_utf8_or_is_a_directory(tmp_path, capsys):
    cfg = tmp_path / "run.toml"
    cfg.write_bytes(b'[run]\nscene = "caf\xe9"\n')
    assert main(["run", "--config", str(cfg)]) == 2
    assert f"{cfg}:2: not UTF-8 text (byte 0xe9)" in capsys.readouterr().err
    assert main(["run", "--config", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_fields_added_later_are_checked_too():
    @dataclasses.dataclass
    class Later:
        pace: float = 1.0
        name: str = "x"
        flags: tuple[int, int] = (1, 2)
        maybe: int | None = None

    assert check_types(Later, {"pace": 2, "maybe": None, "flags": [3, 4]}, "run") == {
        "pace": 2.0, "maybe": None, "flags": (3, 4)}
    with pytest.raises(UserError, match=r"run.name = 3 is an integer; expected a string"):
        check_types(Later, {"name": 3}, "run")
    with pytest.raises(UserError, match=r"run.flags\[1\] = 'b'"):
        check_types(Later, {"flags": [1, "b"]}, "run")
    with pytest.raises(UserError, match="maybe = .none. is a string; expected an integer"):
        check_types(Later, {"maybe": "none"}, "run")


def test_every_runconfig_field_has_a_checked_type():
    good = load_config(None)
    for f in dataclasses.fields(RunConfig):
        check_types(RunConfig, {f.name: getattr(good, f.name)}, "run")  # the defaults pass
        if f.name not in ("world", "kge", "belief"):  # the tables
            with pytest.raises(UserError, match=f"run.{f.name} = "):
                check_types(RunConfig, {f.name: {"a": "table"}}, "run")  # a table fits none of them


def test_belief_table_and_members_are_checked(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[belief]\naccept = 0.9\n\n[[members]]\nname = "ana"\nerror_rate = 0.1\n\n'
                   '[[members]]\nname = "bo"\nkind = "simulated"\n')
    c = load_config(cfg)
    assert c.belief_config().accept == 0.9 and [m["name"] for m in c.household_members()] == ["ana", "bo"]
    cfg.write_text('[belief]\nestimate_named = ["unlikely", "contradicted", "open"]\n')  # an array of any length
    assert load_config(cfg).belief_config().estimate_named == ("unlikely", "contradicted", "open")
    cfg.write_text('[belief]\naccept = 0.9\n\n[[members]]\nname = "ana"\nerror_rate = 0.1\n\n'
                   '[[members]]\nname = "bo"\nkind = "simulated"\n')
    assert load_config(None, {**tomllib.loads(c.to_toml())["run"], "belief": c.belief,
                              "members": c.members}).members == c.members  # to_toml keeps them
    again = tmp_path / "again.toml"
    again.write_text(c.to_toml())
    assert load_config(again).members == c.members and load_config(again).belief == {"accept": 0.9}
    for text, match in (('[belief]\naccept = "high"\n', "belief.accept"),
                        ('[belief]\nacept = 0.9\n', "did you mean 'accept'"),
                        ('[belief]\naccept = 0.1\n', "reject"),
                        ('[belief]\nmodel = "trusting"\n', "did you mean 'trust'"),
                        ('[[members]]\nname = "ana"\nerror_rate = 2\n', "between 0 and 1"),
                        ('[[members]]\nname = "ana"\n\n[[members]]\nname = "ana"\n', "given twice"),
                        ('[[members]]\nnam = "ana"\n', "did you mean 'name'"),
                        ('[belief]\nestimate_named = "unlikely"\n', "estimate_named = 'unlikely' is a string; expected an array"),
                        ('[belief]\nestimate_named = [1]\n', r"estimate_named\[0\] = 1 is an integer"),
                        ('[belief]\nestimate_named = ["embedding"]\n', "estimate_named group")):
        cfg.write_text(text)
        with pytest.raises(UserError, match=match):
            load_config(cfg)


def _fake_run(tmp_path, **files):
    d = tmp_path / "R"
    d.mkdir()
    (d / "config.toml").write_text(RunConfig(sessions=2, seed=1).to_toml())
    for name, text in files.items():
        (d / name).write_text(text)
    return d


@pytest.mark.parametrize("flags", [["--seed", "3"], ["--scene", "small"], ["--relation-rule", "random"],
                                   ["--facts-per-session", "2"], ["--config", "x.toml"]])
def test_resume_refuses_flags_that_would_make_another_run(tmp_path, capsys, flags):
    d = _fake_run(tmp_path)
    assert main(["run", "--resume", str(d), *flags]) == 2
    err = capsys.readouterr().err
    assert f"{flags[0]} cannot change a run under way" in err
    assert load_config(d / "config.toml").seed == 1


def test_resume_honours_sessions_and_max_ticks(tmp_path, capsys):
    from bt_robot.commands.run import _resume_config

    d = _fake_run(tmp_path)
    args = build_parser().parse_args(["run", "--resume", str(d), "--sessions", "3", "--max-ticks", "300"])
    cfg = _resume_config(args)
    assert (cfg.sessions, cfg.max_ticks) == (3, 300)
    stored = load_config(d / "config.toml")
    assert stored.sessions == 3 and stored.max_ticks == RunConfig().max_ticks  # the goal is kept, the stop is not
    assert "3 sessions in all" in capsys.readouterr().out


def test_resume_of_a_run_whose_kb_was_deleted_is_refused(tmp_path, capsys):
    d = _fake_run(tmp_path, **{"sessions.jsonl": '{"session": 0}\n', "state.json": "{}"})
    assert main(["run", "--resume", str(d)]) == 2
    err = capsys.readouterr().err
    assert "knowledge base" in err and "is missing (deleted?)" in err and "sessions.jsonl, state.json" in err
    assert not (d / "kb").exists()


@pytest.mark.slow
def test_relation_rule_flag_reaches_the_run(tmp_path):
    d = tmp_path / "run"
    out = subprocess.run([sys.executable, "-m", "bt_robot.cli", "run", "--scene", "small", "--no-render", "--max-ticks",
                          "20", "--relation-rule", "random", "--run-dir", str(d)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode in (0, 3), out.stderr[-2000:]
    assert "relation rule random" in out.stdout
    assert load_config(d / "config.toml").relation_rule == "random"
