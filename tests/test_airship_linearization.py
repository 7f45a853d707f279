"""Linearization (eq 51): accuracy, the spectra of the Table-2/3 segments, controllability."""

import json

import numpy as np
import pytest

from airship_gym.airship.equilibrium import glide_equilibrium, table3_paper_reading
from airship_gym.airship.linearization import (
    STATE_SCALES,
    controllability_matrix_rank,
    controllability_rank,
    linearize,
    stability_report,
)
from airship_gym.airship.longitudinal import longitudinal_rhs
from airship_gym.airship.parameters import TABLE1
from airship_gym.cli import main

# Largest real part of the eigenvalues other than the four zeros (Table 1). The paper says
# every segment has a right-half-plane eigenvalue (section 3.4); xi = -30 deg has none.
TABLE2_LEADING = {20.0: 0.25619, -20.0: 0.06401, 30.0: 0.26664, -30.0: -0.00487}
TABLE3_LEADING = {20.0: 0.23977, -20.0: 0.01428, 30.0: 0.26262, -30.0: 0.02637}


def test_jacobian_step_independent():
    eq = glide_equilibrium(20.0, 2.0)
    A1, B1 = linearize(eq)
    A2, B2 = linearize(eq, relative_step=1e-4)
    np.testing.assert_allclose(A1, A2, atol=1e-7)
    np.testing.assert_allclose(B1, B2, atol=1e-12)
    assert A1.shape == (9, 9) and B1.shape == (9, 3)


def test_linearization_predicts_small_perturbation():
    eq = glide_equilibrium(-20.0, 2.0)
    A, B = linearize(eq)
    x0 = eq.to_state()
    rng = np.random.default_rng(0)
    dx, du = 1e-4 * STATE_SCALES * rng.normal(size=9), 1e-4 * rng.normal(size=3)
    x = x0.copy()
    x[:9] += dx
    f = longitudinal_rhs(x, du, TABLE1)[:9]
    np.testing.assert_allclose(f, A @ dx + B @ du, atol=1e-9)


def test_integrator_structure():
    # Gamma_y' = u_y, m_q' = u_b: zero rows; B1 has unit entries there (eq 31)
    A, B = linearize(glide_equilibrium(30.0, 2.0))
    np.testing.assert_array_equal(A[6:], 0.0)
    np.testing.assert_array_equal(B[6:], np.eye(3))
    np.testing.assert_array_equal(A[0], np.eye(9)[1])  # theta' = q


@pytest.mark.parametrize("xi", sorted(TABLE2_LEADING))
def test_table2_segment_spectrum_and_controllability(xi):
    r = stability_report(glide_equilibrium(xi, 2.0))
    eig = np.array(r["eigenvalues"])
    zero = np.abs(eig[:, 0]) + np.abs(eig[:, 1]) < 1e-9
    assert zero.sum() == 4 == r["zero_eigenvalues"]  # Gamma_y1, Gamma_y3, m_q, ballast
    assert eig[~zero, 0].max() == pytest.approx(TABLE2_LEADING[xi], abs=1e-5)
    assert r["unstable"] is (xi != -30.0)  # the paper's claim fails for xi = -30 deg
    assert r["max_real_part"] == pytest.approx(max(TABLE2_LEADING[xi], 0.0), abs=1e-5)
    assert r["controllability_rank"] == 9


@pytest.mark.parametrize("xi", sorted(TABLE3_LEADING))
def test_table3_segment_spectrum_and_controllability(xi):
    eq = table3_paper_reading(xi)
    r = stability_report(eq)
    eig = np.array(r["eigenvalues"])
    nonzero = np.abs(eig[:, 0]) + np.abs(eig[:, 1]) > 1e-9
    assert eig[nonzero, 0].max() == pytest.approx(TABLE3_LEADING[xi], abs=1e-5)
    assert r["unstable"] and r["controllability_rank"] == 9
    A, B = linearize(eq)
    assert controllability_matrix_rank(A, B) == 9


def test_zero_eigenvalue_is_defective():
    # 4-fold zero with geometric multiplicity 3: a ballast-momentum error drifts linearly,
    # so even xi = -30 deg is not asymptotically stable open loop.
    A, _ = linearize(glide_equilibrium(-30.0, 2.0))
    As = A * STATE_SCALES[None, :] / STATE_SCALES[:, None]
    assert np.linalg.matrix_rank(As, tol=1e-7) == 6
    assert np.linalg.matrix_rank(As @ As, tol=1e-7) == 5


def test_controllability_rank_detects_uncontrollable():
    A, B = linearize(glide_equilibrium(20.0, 2.0))
    assert controllability_rank(A, B[:, :2]) == 8  # without u_b, m_q is unreachable
    assert controllability_matrix_rank(A, B[:, :2]) == 8
    assert controllability_rank(np.diag([1.0, 2.0]), np.array([[1.0], [0.0]])) == 1


def test_cli_linearize_json(capsys):
    assert main(["linearize", "--glide-angle", "-30", "--airspeed", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controllability_rank"] == 9 and len(out["eigenvalues"]) == 9
    assert all(len(p) == 2 for p in out["eigenvalues"])
    assert out["max_real_part"] == pytest.approx(0.0, abs=1e-9)


def test_cli_linearize_table_and_infeasible(capsys):
    assert main(["linearize", "--glide-angle", "20", "--airspeed", "2"]) == 0
    assert "controllability_rank" in capsys.readouterr().out
    assert main(["linearize", "--glide-angle", "3", "--airspeed", "2"]) == 2
    assert "infeasible" in capsys.readouterr().err
