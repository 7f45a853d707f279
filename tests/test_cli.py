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
