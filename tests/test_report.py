import json

from bt_robot.cli import main
from bt_robot.config import RunConfig
from bt_robot.report import compare_runs, load_runs, main_table, write_report


def _run_dir(tmp_path, name, shares, prior="thor_u"):
    d = tmp_path / name
    d.mkdir()
    (d / "config.toml").write_text(RunConfig(prior=prior, prior_share=1.0, relation_rule="least_known").to_toml())
    recs = [{"session": 0, "prior": True, "thor_u_test": {"mrr": 0.7, "hits10": 0.9}, "loss": [1.0, 0.5]}]
    for i, s in enumerate(shares, 1):
        recs.append({"session": i, "questions": 20, "confirmed": int(s * 10), "answered_yes_no": 10, "confirmed_share": s,
                     "home_exam": {"mrr": 0.1 * i, "hits10": 0.2 * i},
                     "thor_u_test": {"mrr": 0.7, "hits10": 0.9}, "train_facts": 12, "affirmed": 3, "epochs": 5,
                     "train_seconds": 1.0, "loss": [1.0, 0.8], "valid_mrr": [0.5, 0.6],
                     "findable_questions": 8, "confirmed_of_findable": round(s * 10 / 8, 4)})
    (d / "sessions.jsonl").write_text("\n".join(json.dumps(r) for r in recs) + "\n")
    return d


def test_report_tables_and_plots(tmp_path):
    d = _run_dir(tmp_path, "a", [0.2, 0.5])
    path = write_report(d, RunConfig(prior_share=1.0), [json.loads(x) for x in (d / "sessions.jsonl").read_text().splitlines()])
    text = path.read_text()
    assert "| 2 | 20 | 5 / 10 | 0.500 |" in text
    assert (d / "plots" / "sessions.png").stat().st_size > 5000 and (d / "plots" / "curves.png").exists()
    assert "| 0.625 (8) |" in text  # session 2: 5 confirmed of 8 questions with something to find
    assert "prior knowledge `thor_u`" in text
    half = write_report(d, RunConfig(prior_share=0.5), [json.loads(x) for x in (d / "sessions.jsonl").read_text().splitlines()])
    assert "prior knowledge `thor_u 50%`" in half.read_text()
    assert "0 (prior)" in main_table([json.loads(x) for x in (d / "sessions.jsonl").read_text().splitlines()])


def test_compare_runs_one_row_a_run(tmp_path, capsys):
    a, b = _run_dir(tmp_path, "a", [0.2, 0.5]), _run_dir(tmp_path, "b", [0.4, 0.3], prior="none")
    table = compare_runs(load_runs([a, b]))
    assert "| a | thor_u |" in table and "0.200 -> 0.500" in table and "| b | none |" in table
    assert main(["report", str(a), str(b)]) == 0 and "0.400 -> 0.300" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "missing")]) == 2


def test_group_table_means_runs_of_the_same_settings(tmp_path, capsys):
    from bt_robot.report import group_table

    a, b = _run_dir(tmp_path, "a", [0.2, 0.5]), _run_dir(tmp_path, "b", [0.4, 0.3])
    c = _run_dir(tmp_path, "c", [0.9, 0.1], prior="none")
    table = group_table(load_runs([a, b, c]))
    rows = [r for r in table.splitlines() if "share confirmed (yes / no answers)" in r]
    assert "| thor_u | least_known | 2 | share confirmed (yes / no answers) | 0.30 ± 0.10 | 0.40 ± 0.10 |" in rows
    assert "| none | least_known | 1 | share confirmed (yes / no answers) | 0.90 ± 0.00 | 0.10 ± 0.00 |" in rows
    assert ("| thor_u | least_known | 2 | share confirmed (questions with something to find) | 0.38 ± 0.12 "
            "| 0.50 ± 0.12 |") in table
    png = tmp_path / "groups.png"
    assert main(["report", str(a), str(b), str(c), "--plot", str(png)]) == 0
    assert png.stat().st_size > 5000 and "0.30 ± 0.10" in capsys.readouterr().out
