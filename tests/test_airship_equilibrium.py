"""Steady-glide design (section 3.3): Tables 2 and 3, feasibility, fixed points of eq (31)."""

import json
import math

import numpy as np
import pytest

from airship_gym.airship.equilibrium import (
    TABLE1_EXACT_RATIOS,
    TABLE2,
    TABLE3,
    feasible_glide_angle_range_deg,
    glide_equilibrium,
    glide_equilibrium_in_wind,
    table3_paper_reading,
)
from airship_gym.airship.longitudinal import longitudinal_rhs
from airship_gym.airship.parameters import TABLE1

KEYS = ("alpha_deg", "theta_deg", "u", "w", "r_y1", "m_q")


def _half_unit(printed: float) -> float:
    """Half a unit in the last printed decimal of ``printed`` (plus float slack)."""
    text = repr(printed)
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** (-decimals) + 1e-9


def _columns(table: dict) -> list[dict]:
    n = len(table["glide_angle_deg"])
    return [{k: v[i] for k, v in table.items()} for i in range(n)]


@pytest.mark.parametrize("col", _columns(TABLE2), ids=lambda c: f"xi={c['glide_angle_deg']}")
def test_reproduces_table2(col):
    # alpha, theta, u, w, r_y1 to the printed digits (half a unit of the last one; the
    # 4-decimal alpha/theta at +-30 deg differ by 5.0e-5 deg, so we allow 1e-4 deg).
    # m_q only to 5e-4 kg: the paper's m_bar is ~4e-5 relative off the Table-1 value
    # (reproduced with TABLE1_EXACT_RATIOS, test below).
    d = glide_equilibrium(col["glide_angle_deg"], col["airspeed"]).as_dict()
    for k in ("alpha_deg", "theta_deg"):
        assert d[k] == pytest.approx(col[k], abs=max(_half_unit(col[k]), 1e-4)), k
    for k in ("u", "w", "r_y1"):
        assert d[k] == pytest.approx(col[k], abs=_half_unit(col[k])), k
    assert d["m_q"] == pytest.approx(col["m_q"], abs=5e-4)


@pytest.mark.parametrize("col", _columns(TABLE3), ids=lambda c: f"xi={c['glide_angle_deg']}")
def test_reproduces_table3_paper_reading(col):
    # Paper's reading: air velocity + wind (0.5 m/s toward 155 deg) added in the inertial
    # frame, eqs 42-49 at the ground velocity. u, w, r_y1 to the printed digits; alpha and
    # theta to 2e-4 deg (max found 1.6e-4), m_q to 3e-4 kg (max found 2.5e-4).
    d = table3_paper_reading(col["glide_angle_deg"], col["airspeed"]).as_dict()
    for k in ("alpha_deg", "theta_deg"):
        assert d[k] == pytest.approx(col[k], abs=2e-4), k
    for k in ("u", "w", "r_y1"):
        assert d[k] == pytest.approx(col[k], abs=_half_unit(col[k])), k
    assert d["m_q"] == pytest.approx(col["m_q"], abs=3e-4)


@pytest.mark.parametrize("table", ["table2", "table3"])
def test_exact_ratio_coefficients_reproduce_every_digit(table):
    # C_X0 = 0.1 C_X1, C_Z1 = 4 C_X1, C_X1 = -2.46108 (same printed Table 1): all digits of
    # Table 3 at half a unit; Table 2's m_q to 7e-5 kg, its 4-decimal angles to 5e-5 deg.
    p = TABLE1_EXACT_RATIOS
    src = TABLE2 if table == "table2" else TABLE3
    for col in _columns(src):
        if table == "table2":
            d = glide_equilibrium(col["glide_angle_deg"], col["airspeed"], p).as_dict()
        else:
            d = table3_paper_reading(col["glide_angle_deg"], col["airspeed"], params=p).as_dict()
        for k in KEYS:
            tol = 1e-4 if (table == "table2" and k == "m_q") else _half_unit(col[k]) + 1e-6
            assert d[k] == pytest.approx(col[k], abs=tol), (col["glide_angle_deg"], k)


def test_feasible_range_matches_eq44():
    (lo1, hi1), (lo2, hi2) = feasible_glide_angle_range_deg(TABLE1)
    p = TABLE1  # eq (44) with C_Z0 = 0: tan xi = (2 C_X1/C_Z1) sqrt(C_X0/C_X1)
    bound = math.degrees(math.atan(2 * p.C_X1 / p.C_Z1 * math.sqrt(p.C_X0 / p.C_X1)))
    assert (lo1, hi2) == (-90.0, 90.0)
    assert hi1 == pytest.approx(-bound, abs=1e-12) and lo2 == pytest.approx(bound, abs=1e-12)
    assert bound == pytest.approx(8.9848, abs=1e-4)
    glide_equilibrium(bound + 1e-6, 2.0)  # just feasible


@pytest.mark.parametrize("xi", [0.0, 5.0, -8.9])
def test_infeasible_glide_angle_names_angle_and_range(xi):
    with pytest.raises(ValueError, match=r"infeasible.*8\.98"):
        glide_equilibrium(xi, 2.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_bad_airspeed_raises(bad):
    with pytest.raises(ValueError, match="airspeed"):
        glide_equilibrium(20.0, bad)


def test_too_fast_needs_negative_balloonet_mass():
    with pytest.raises(ValueError, match="negative balloonet mass"):
        glide_equilibrium(20.0, 6.0)


def test_small_alpha_root_for_descents():
    # eq (45) as printed takes the large root for xi < 0; we take the small one (symmetry).
    for xi in (15.0, 45.0, 80.0):
        up, down = glide_equilibrium(xi, 2.0), glide_equilibrium(-xi, 2.0)
        assert down.alpha == pytest.approx(-up.alpha, abs=1e-15)
        assert abs(up.alpha) < math.radians(15)


def test_vertical_glide_eq46():
    # cos xi = 0: alpha = -C_Z0/C_Z1 = 0 (eq 46); theta = 90 deg needs r_y3 from eq (49).
    with pytest.raises(ValueError, match="eq 49"):
        glide_equilibrium(90.0, 1.0)
    eq = glide_equilibrium(90.0, 1.0, r_y3=0.0)
    assert eq.alpha == 0.0 and eq.r_y1 == 0.0


@pytest.mark.parametrize("xi", [20.0, -20.0, 30.0, -30.0, 12.0, -60.0])
def test_equilibrium_is_fixed_point(xi):
    eq = glide_equilibrium(xi, 2.0)
    x = eq.to_state(TABLE1)
    assert x[6] == TABLE1.m_y * eq.u and x[7] == TABLE1.m_y * eq.w  # eq (39)
    dx = longitudinal_rhs(x, np.zeros(3), TABLE1)
    np.testing.assert_allclose(dx[:9], 0.0, atol=1e-12)
    # the position moves along the glide path at the airspeed (eq 6)
    assert math.atan2(-dx[10], dx[9]) == pytest.approx(math.radians(xi), abs=1e-12)
    assert math.hypot(dx[9], dx[10]) == pytest.approx(2.0, abs=1e-12)


def test_wind_trim_moves_at_the_requested_ground_velocity():
    eq = glide_equilibrium_in_wind(20.0, 2.0, 0.5, 155.0)
    dx = longitudinal_rhs(eq.to_state(), np.zeros(3), TABLE1, eq.wind_body)
    assert math.atan2(-dx[10], dx[9]) == pytest.approx(math.radians(20.0), abs=1e-12)
    assert math.hypot(dx[9], dx[10]) == pytest.approx(2.0, abs=1e-12)
    # air-relative trim = the still-air design at the air-relative path angle and speed
    still = glide_equilibrium(math.degrees(eq.glide_angle), eq.airspeed)
    assert eq.u - eq.wind_u == pytest.approx(still.u, abs=1e-14)
    assert eq.theta == still.theta and eq.r_y1 == still.r_y1 and eq.m_q == still.m_q


def test_zero_wind_trim_is_the_still_air_design():
    a = glide_equilibrium_in_wind(-25.0, 1.5, 0.0, 0.0)
    b = glide_equilibrium(-25.0, 1.5)
    np.testing.assert_allclose(a.to_state(), b.to_state(), atol=1e-14)


@pytest.mark.parametrize("ground", [(20.0, 2.0), (-30.0, 1.8), (40.0, 1.5)])
def test_wind_trim_is_fixed_point(ground):
    # Needs the Galilean-invariant Munk moment (params.wind_munk_moment = "air-relative",
    # the default); the print's (M V - M_wf V_w) x V leaves q' = -0.0107 rad/s^2 here.
    eq = glide_equilibrium_in_wind(*ground, 0.5, 155.0)
    dx = longitudinal_rhs(eq.to_state(), np.zeros(3), TABLE1, eq.wind_body)
    np.testing.assert_allclose(dx[:9], 0.0, atol=1e-12)


def test_cli_equilibrium_json(capsys):
    from airship_gym.cli import main

    assert main(["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("alpha_deg", "theta_deg", "u", "w", "r_y1", "m_q", "m_bar"):
        assert k in out
    assert out["alpha_deg"] == pytest.approx(-4.141, abs=5e-4)
    assert out["r_y1"] == pytest.approx(-0.6989, abs=5e-5)


def test_cli_equilibrium_wind_and_table(capsys):
    from airship_gym.cli import main

    args = ["equilibrium", "--glide-angle", "20", "--airspeed", "2", "--wind-speed", "0.5",
            "--wind-angle", "155"]
    assert main([*args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["theta_deg"] == pytest.approx(
        glide_equilibrium_in_wind(20.0, 2.0, 0.5, 155.0).theta_deg)
    assert main(args) == 0
    text = capsys.readouterr().out
    assert text.startswith("| quantity | value |") and "m_bar" in text


def test_cli_equilibrium_infeasible_exit_2(capsys):
    from airship_gym.cli import main

    assert main(["equilibrium", "--glide-angle", "5", "--airspeed", "2"]) == 2
    err = capsys.readouterr().err
    assert "glide angle 5 deg is infeasible" in err and "8.985" in err
