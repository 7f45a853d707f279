"""pd-heading on Airship6DOF-v0: lateral design, heading tracking, planar consistency, CLI."""

import json

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.airship.equilibrium import glide_equilibrium
from airship_gym.airship.parameters import TABLE1
from airship_gym.cli import main
from airship_gym.evaluation import episode_metrics, run_episode
from baselines import make_baseline
from baselines.sixdof_pd_heading import lateral_linearization

ENV_ID = "airship_gym/Airship6DOF-v0"
SHORT = {"segment_duration": 60.0, "transition_time": 10.0}


def _run(env_kwargs=None, policy_kwargs=None, env_id=ENV_ID, policy="pd-heading"):
    env = gym.make(env_id, **(env_kwargs or {}))
    pol = make_baseline(policy, env, **(policy_kwargs or {}))
    rec = run_episode(env, pol, seed=0)
    return rec, episode_metrics(env, rec), pol


def test_lateral_linearization_structure():
    """Yaw does not enter the dynamics; psi' = r / cos(theta) at the trim; U_y2 drives r_y2''."""
    eq = glide_equilibrium(20.0, 2.0)
    A, B = lateral_linearization(eq, TABLE1)
    np.testing.assert_allclose(A[:, 4], 0.0, atol=1e-9)  # psi column
    assert A[4, 2] == pytest.approx(1.0 / np.cos(eq.theta), rel=1e-8)
    np.testing.assert_allclose(B[6], [0.0, 1.0], atol=1e-9)
    assert B[2, 0] < 0  # positive rudder yaws nose-left (Table 1 placeholders)
    # the roll-yaw modes are stable; the rest are the psi and ballast integrators
    eig = np.linalg.eigvals(A)
    assert np.sum(np.abs(eig) < 1e-6) == 3 and np.all(eig.real < 1e-6)


def test_default_path_with_turns_is_tracked():
    rec, m, pol = _run()
    assert rec.truncated and not rec.terminated and not m["diverged"]
    assert all(np.max(np.abs(e)) < 1.0 for e in pol.closed_loop_eigenvalues)
    assert np.all(np.abs(m["final_glide_angle_error_deg"]) < 0.1)
    assert np.all(np.abs(m["final_speed_error"]) < 0.02)
    assert np.all(np.abs(m["final_heading_error_deg"]) < 1.0)
    assert m["max_lateral_deviation"] < 12.0 and m["max_abs_roll_deg"] < 10.0
    assert m["max_abs_action"] <= 1.0


@pytest.mark.parametrize("env_kwargs", [
    {"wind_speed": 0.5, "wind_heading_deg": 60.0, "wind_angle_deg": 170.0, **SHORT},
    {"wind_speed": 0.3, "gust_intensity": 0.1, "ballast_axes": 3, **SHORT},
])
def test_tracks_in_3d_wind(env_kwargs):
    rec, m, _ = _run(env_kwargs)
    assert rec.truncated and not m["diverged"]
    assert np.all(np.abs(m["final_heading_error_deg"]) < 3.0)
    assert m["rms_lateral_deviation"] < 10.0


def test_pd_longitudinal_option_and_line_of_sight_help():
    kw = {"path": (20.0, -20.0), "headings_deg": (0.0, 30.0), **SHORT}
    _, m_los, _ = _run(kw)
    _, m_hold, _ = _run(kw, {"lookahead": None})
    assert m_los["rms_lateral_deviation"] < m_hold["rms_lateral_deviation"]
    rec, m, _ = _run(kw, {"longitudinal": "pd"})
    assert rec.truncated and np.all(np.abs(m["final_heading_error_deg"]) < 3.0)
    env = gym.make(ENV_ID)
    for bad in ({"longitudinal": "lqr"}, {"lookahead": -1.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            make_baseline("pd-heading", env, **bad)
    with pytest.raises(ValueError, match="Airship6DOF"):
        make_baseline("pd-heading", gym.make("airship_gym/AirshipGlide-v0"))


def test_straight_path_reproduces_the_planar_planned_transition():
    kw = {"path": (20.0, -20.0, 30.0), **SHORT}
    _, m6, _ = _run({**kw, "headings_deg": (0.0, 0.0, 0.0)})
    _, mg, _ = _run(kw, env_id="airship_gym/AirshipGlide-v0", policy="planned-transition")
    for key in ("final_glide_angle_error_deg", "final_speed_error"):
        np.testing.assert_allclose(m6[key], mg[key], atol=1e-6)
    assert m6["max_lateral_deviation"] == 0.0
    assert m6["rms_path_deviation"] == pytest.approx(mg["rms_path_deviation"], abs=1e-4)


def test_cli_evaluate_scores_pd_heading(capsys):
    code = main(["evaluate", "--env", ENV_ID, "--policy", "pd-heading", "--json",
                 "--env-kwargs", json.dumps({"path": [20, -20], "headings_deg": [0, 30],
                                             **SHORT})])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["policy"] == "pd-heading" and out["diverged"] == 0.0
    assert len(out["final_heading_error_deg"]) == 2


def test_reproduce_sixdof_quick_writes_figures_and_agrees_with_planar(tmp_path):
    from airship_gym.reproduction.airship_6dof import reproduce_sixdof

    md, result = reproduce_sixdof(tmp_path, quick=True)
    json.dumps(result)  # json-able
    c = result["planar_consistency"]
    assert c["max_end_difference"]["glide_angle_deg"] < 1e-5 and c["max_lateral_state"] == 0.0
    assert c["max_end_difference"]["r_y1"] < 1e-9 and c["max_end_difference"]["m_q"] < 1e-9
    for run in result["turning"].values():
        assert run["truncated"] and not run["diverged"]
        assert all((tmp_path / f).stat().st_size > 0 for f in run["figures"])
    assert "6-DOF" in md and "max abs diff vs planar" in md
