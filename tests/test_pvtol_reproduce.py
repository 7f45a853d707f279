"""``airship-gym reproduce pvtol`` on a shortened configuration."""

import argparse
import json
import os

from airship_gym.cli import COMMAND_MODULES
from airship_gym.commands import reproduce
from airship_gym.reproduction import TARGETS
from airship_gym.reproduction.pvtol import PVTOLReproductionConfig, markdown, run


def test_reproduce_is_a_subcommand_with_pvtol_target():
    assert "airship_gym.commands.reproduce" in COMMAND_MODULES
    parser = argparse.ArgumentParser()
    reproduce.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["reproduce", "pvtol", "--out", "x", "--json"])
    assert args.target == "pvtol" and args.json
    assert "pvtol" in TARGETS


def test_reproduce_smoke_writes_figures_and_tables(tmp_path):
    cfg = PVTOLReproductionConfig(episode_duration=8.0, switch_time=4.0, epsilons=(0.4,),
                                  windows=((2.0, 4.0), (6.0, 8.0)))
    result = run(cfg, str(tmp_path), progress=False)
    for name in ("sim1_errors", "sim1_tracks", "sim1_plane", "sim1_phi", "sim2_errors",
                 "sim3_errors", "eps_sweep_y", "eps_sweep_phi"):
        assert os.path.getsize(tmp_path / f"{name}.png") > 1000
    stored = json.loads((tmp_path / "pvtol.json").read_text())
    assert set(stored["results"]) == {"sim1", "sim2", "sim3", "sweep_redesigned",
                                      "sweep_fixed_design"}
    assert stored["results"]["sim3"]["min-norm"]["metrics"]["[6,8)"]["rms_error_y"] >= 0
    table = (tmp_path / "pvtol.md").read_text()
    assert "| iid-lqr |" in table and "-3.1623" in table
    assert markdown(result).strip() == table.strip()
