"""The console script: every subcommand parses, bad JSON flags give a clear error."""

import pytest

from airship_gym.cli import build_parser, main


def test_help_lists_subcommands(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--help"])
    out = capsys.readouterr().out
    assert "evaluate" in out and "demo" in out


def test_bad_env_kwargs_json_names_the_flag(capsys):
    rc = main(["evaluate", "--env", "airship_gym/PVTOLTrack-v0", "--policy", "iid-lqr",
               "--env-kwargs", "{not json"])
    assert rc == 2
    assert "--env-kwargs" in capsys.readouterr().err


@pytest.mark.parametrize(("flags", "results", "doc"), [
    ([], "results/benchmark", None),  # never into the docs/ of whatever directory it runs in
    (["--write-docs"], "docs/benchmarks", "docs/benchmarks.md"),
    (["--results", "r", "--doc", "d.md"], "r", "d.md"),
])
def test_benchmark_writes_the_report_only_when_asked(tmp_path, monkeypatch, flags, results, doc):
    import train.studies.benchmark

    seen = {}
    monkeypatch.setattr(train.studies.benchmark, "run_benchmark", lambda **kw: seen.update(kw) or 0)
    from train.studies.report import ANSWER, EXPECTATIONS

    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs").mkdir()
    report, readme = tmp_path / "docs" / "benchmarks.md", tmp_path / "README.md"
    report.write_text(f"# Benchmarks\n{ANSWER.begin}\nold\n{ANSWER.end}")
    readme.write_text(f"# Readme\n{EXPECTATIONS.begin}\nold\n{EXPECTATIONS.end}")
    assert main(["benchmark", *flags]) == 0
    assert (seen["results"], seen["doc"]) == (results, doc)
    # --write-docs also regenerates the answer and the README's expectations (here: no
    # summaries, so empty blocks); without it neither file changes
    rewritten = "old" not in report.read_text() and "old" not in readme.read_text()
    assert rewritten == ("--write-docs" in flags)


@pytest.mark.parametrize("flags", [["--write-docs"], ["--write-docs", "--results", "r"]])
def test_benchmark_write_docs_is_refused_outside_the_repository_root(tmp_path, monkeypatch,
                                                                     capsys, flags):
    monkeypatch.chdir(tmp_path)
    if "--results" in flags:
        (tmp_path / "docs").mkdir()
        (tmp_path / "docs" / "benchmarks.md").write_text("# Benchmarks\n")
    assert main(["benchmark", *flags]) == 2
    assert "--write-docs" in capsys.readouterr().err


def test_report_rewrites_the_answer_and_the_expectations(tmp_path, capsys):
    from train.studies.report import ANSWER, EXPECTATIONS

    doc, readme = tmp_path / "benchmarks.md", tmp_path / "README.md"
    doc.write_text(f"# Benchmarks\n{ANSWER.begin}\nold\n{ANSWER.end}")
    readme.write_text(f"# Readme\n{EXPECTATIONS.begin}\nold\n{EXPECTATIONS.end}")
    assert main(["report", "--results", str(tmp_path / "none"), "--doc", str(doc),
                 "--readme", str(readme)]) == 0
    assert "old" not in doc.read_text() and "old" not in readme.read_text()
    assert main(["report", "--doc", str(tmp_path / "absent.md")]) == 2
    assert "airship-gym report: error:" in capsys.readouterr().err


def test_ablation_dry_run_prints_each_rows_command(tmp_path, capsys):
    from train.studies.ablation import rows

    assert main(["ablation", "--dry-run", "--out", str(tmp_path / "runs")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == len(rows()) and all(line.startswith("[new] ") for line in lines)
    assert not (tmp_path / "runs").exists()
