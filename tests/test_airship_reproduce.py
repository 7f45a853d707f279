"""``airship-gym reproduce airship``: Tables 2-3, the stability table, a shortened simulation."""

import argparse
import json
import os

import pytest

from airship_gym.commands import reproduce
from airship_gym.reproduction import TARGETS, load_target
from airship_gym.reproduction.airship import (
    TABLE_VARS,
    AirshipReproductionConfig,
    half_printed_digit,
    markdown,
    run,
    stability_table,
    table_comparison,
)


def test_airship_is_a_reproduce_target():
    assert "airship" in TARGETS and load_target("airship").DEFAULT_OUT.endswith("airship")
    parser = argparse.ArgumentParser()
    reproduce.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["reproduce", "airship", "--json"])
    assert args.target == "airship" and args.json


def test_table2_matches_every_printed_digit():
    t = table_comparison("table2")
    assert t["within_tolerance"]
    for var in TABLE_VARS:
        for j, d in enumerate(t["rows"][var]["difference"]):
            # m_q only to 5e-4 kg: the paper's constants differ (TABLE1_EXACT_RATIOS)
            tol = 5e-4 if var == "m_q" else half_printed_digit("table2", var, j)
            assert abs(d) <= tol, (var, j, d)
    assert half_printed_digit("table2", "alpha_deg", 0) == pytest.approx(5e-4)  # "-4.141"


def test_table3_paper_reading_matches_at_the_stated_tolerance():
    t = table_comparison("table3")
    assert t["within_tolerance"]
    loose = {"alpha_deg": 2e-4, "theta_deg": 2e-4, "m_q": 3e-4}
    for var in TABLE_VARS:
        for j, d in enumerate(t["rows"][var]["difference"]):
            assert abs(d) <= loose.get(var, half_printed_digit("table3", var, j)), (var, j, d)
    # evaluated at the ground velocity: Table 3's first column flies 18.34 deg at 1.5025 m/s
    assert t["evaluated_at_glide_angle_deg"][0] == pytest.approx(18.338, abs=1e-3)
    assert t["evaluated_at_speed"][0] == pytest.approx(1.5025, abs=1e-4)


def test_every_segment_is_controllable_and_only_table2_minus_30_is_stable():
    rows = stability_table()
    assert len(rows) == 8
    assert all(r["controllability_rank"] == 9 for r in rows)
    stable = [(r["table"], r["glide_angle_deg"]) for r in rows if not r["unstable"]]
    assert stable == [("table2", -30.0)]  # contradicts sec 3.4's "every segment unstable"


def test_reproduce_smoke_writes_figures_and_tables(tmp_path):
    cfg = AirshipReproductionConfig(path=(20.0, -20.0), segment_duration=20.0, dt=0.5,
                                    sixdof="quick")
    result = run(cfg, str(tmp_path), progress=False)
    for group in ("sec41", "sec42"):
        for kind in ("states", "internal", "path"):
            assert os.path.getsize(tmp_path / f"{group}_{kind}.png") > 1000
    stored = json.loads((tmp_path / "airship.json").read_text())
    assert set(stored["results"]) == {"sec41", "sec42"}
    assert len(stored["results"]["sec42"]) == 2
    for runs in stored["results"].values():
        for r in runs.values():
            assert len(r["metrics"]["final_glide_angle_error_deg"]) == 2
            assert not r["metrics"]["diverged"]
    still, windy = stored["results"]["sec41"].values()
    # a constant wind leaves the air-relative motion unchanged (Galilean invariance)
    assert still["metrics"]["final_glide_angle_error_deg"] == pytest.approx(
        windy["metrics"]["final_glide_angle_error_deg"], abs=1e-4)  # RK4 error at dt = 0.5
    assert stored["table2"]["within_tolerance"] and stored["table3_paper_reading"][
        "within_tolerance"]
    assert "planar_consistency" in stored["sixdof"]
    table = (tmp_path / "airship.md").read_text()
    assert "6-DOF" in table
    assert "52.4427" in table and "xi = -30 deg has no right-half-plane eigenvalue" in table
    assert markdown(result).strip() == table.strip()
