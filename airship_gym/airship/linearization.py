"""Small-perturbation linearization of eq (31) at a steady glide: eqs (50)-(51), section 3.4.

``A1`` (9x9) acts on x1 = (theta, q, u, w, r_y1, r_y3, Gamma_y1, Gamma_y3, m_q) and ``B1``
(9x3) on u1 = (u_y1, u_y3, u_b). The inertial position (b1, b3) is left out, as in eq (51):
nothing depends on it.

What the eigenvalues say (Table 1 parameters; pinned in tests/test_airship_linearization.py):

* Gamma_y' = u_y and m_q' = u_b are pure integrators of the inputs: three zero rows of A1.
  r_y1 and r_y3 enter only the pitch moment (at q = 0), so one combination of them is
  neutral too: 0 is a 4-fold eigenvalue, with a 2x2 Jordan block (rank A1 = 6,
  rank A1^2 = 5): a ballast-momentum error makes the ballast drift linearly in time. So no
  segment is asymptotically stable open loop, and "unstable" in the paper's sense (section
  3.4: "A_e has eigenvalues in the right half-plane") means an eigenvalue with real part > 0.
* Table 2, in that sense: xi = 20 deg (real 0.2562), xi = -20 deg (pair 0.0640 +- 0.2078i)
  and xi = 30 deg (real 0.2666) are unstable; **xi = -30 deg is not**: the other five
  eigenvalues are -0.5042, -0.0274 +- 0.3534i, -0.0049 +- 0.1442i, so the paper's "every
  segment is unstable" is false for that segment. Table 3 (paper reading): all four have an
  eigenvalue with real part > 0 (0.2398, 0.0143 +- 0.3464i, 0.2626, 0.0264 +- 0.3921i).
* Every segment of both tables is controllable, rank 9 (PBH and Kalman), as the paper says.
"""

from __future__ import annotations

import numpy as np

from airship_gym.airship.equilibrium import GlideEquilibrium
from airship_gym.airship.longitudinal import longitudinal_rhs
from airship_gym.airship.parameters import TABLE1, AirshipParameters

N_X1 = 9  # eq (51): x1 = first 9 states of eq (31)
N_U1 = 3  # eq (51): u1 = (u_y1, u_y3, u_b)

STATE_SCALES = np.array([0.1, 0.01, 0.1, 0.1, 0.1, 0.1, 10.0, 10.0, 1.0])
"""Typical perturbation sizes of x1 [rad, rad/s, m/s, m/s, m, m, kg m/s, kg m/s, kg]: the
finite-difference steps and the balancing of the controllability test use them."""
INPUT_SCALES = np.array([1.0, 1.0, 0.1])
"""Typical input sizes [N, N, kg/s]."""

FD_RELATIVE_STEP = 1e-5
"""Central-difference step as a fraction of :data:`STATE_SCALES` / :data:`INPUT_SCALES`:
~eps^(1/3) balances the O(h^2) truncation and O(eps/h) round-off errors (the rhs is smooth at
q = 0 except the signed quadratic damping q|q|, whose derivative error is O(h) ~ 1e-5 of the
unit-scale K2 entry, ~3e-3 N m s/rad out of |K1| = 300)."""


def _rhs_x1(
    x1: np.ndarray, u1: np.ndarray, x_full: np.ndarray, params: AirshipParameters,
    wind: np.ndarray | None,
) -> np.ndarray:
    """eq (31) rates of x1 for batched x1 (N, 9), u1 (N, 3), the other states from x_full."""
    x = np.repeat(x_full[None, :], len(x1), axis=0)
    x[:, :N_X1] = x1
    return longitudinal_rhs(x, u1, params, wind)[:, :N_X1]


def linearize(
    equilibrium: GlideEquilibrium | np.ndarray,
    params: AirshipParameters = TABLE1,
    wind: np.ndarray | None = None,
    relative_step: float = FD_RELATIVE_STEP,
) -> tuple[np.ndarray, np.ndarray]:
    """``(A1, B1)`` of eq (51) at ``equilibrium`` by central differences of eq (31).

    ``equilibrium`` is a :class:`GlideEquilibrium` (its wind sample is used when ``wind``
    is None) or an eq-(31) state (11,) with zero inputs. All 2 (9 + 3) perturbed rhs
    evaluations run as one batch.
    """
    if isinstance(equilibrium, GlideEquilibrium):
        x0 = equilibrium.to_state(params)
        if wind is None and (equilibrium.wind_u or equilibrium.wind_w):
            wind = equilibrium.wind_body
    else:
        x0 = np.asarray(equilibrium, dtype=float).reshape(-1)
    if wind is not None:
        wind = np.asarray(wind, dtype=float)
    n = N_X1 + N_U1
    steps = relative_step * np.concatenate([STATE_SCALES, INPUT_SCALES])
    dz = np.diag(steps)
    z0 = np.concatenate([x0[:N_X1], np.zeros(N_U1)])
    z = np.concatenate([z0 + dz, z0 - dz])  # (2n, 12): +h then -h for each coordinate
    f = _rhs_x1(z[:, :N_X1], z[:, N_X1:], x0, params, wind)
    J = (f[:n] - f[n:]).T / (2.0 * steps)  # central differences, column j = d f / d z_j
    return J[:, :N_X1], J[:, N_X1:]


def controllability_rank(
    A: np.ndarray, B: np.ndarray, tol: float | None = None,
    state_scales: np.ndarray | None = None, input_scales: np.ndarray | None = None,
) -> int:
    """Rank of (A, B) by the PBH test: min over eigenvalues lambda of rank [A - lambda I, B].

    The system is first balanced, x = S x~, u = T u~ with diagonal scales (default
    :data:`STATE_SCALES`, :data:`INPUT_SCALES` for 9x3 systems, else 1), so that the
    singular values compare quantities of like size. ``rank [A - lambda I, B]`` counts
    singular values above ``tol`` relative to the largest (default 1e-8 ~ sqrt(eps) times the
    finite-difference accuracy of A). Returns ``n - max over lambda of the rank deficiency``
    (= n if and only if controllable; otherwise n minus the largest uncontrollable
    eigenvalue multiplicity the test sees -- a lower bound of the controllable dimension).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[0]
    if state_scales is None:
        state_scales = STATE_SCALES if n == N_X1 else np.ones(n)
    if input_scales is None:
        input_scales = INPUT_SCALES if B.shape[1] == N_U1 and n == N_X1 else np.ones(B.shape[1])
    S = np.asarray(state_scales, dtype=float)
    A_s = A * S[None, :] / S[:, None]  # S^-1 A S
    B_s = B * np.asarray(input_scales, dtype=float)[None, :] / S[:, None]  # S^-1 B T
    tol = 1e-8 if tol is None else float(tol)
    worst = 0
    for lam in np.linalg.eigvals(A_s):
        M = np.hstack([A_s - lam * np.eye(n), B_s])
        sv = np.linalg.svd(M, compute_uv=False)
        worst = max(worst, n - int(np.sum(sv > tol * sv[0])))
    return n - worst


def controllability_matrix_rank(A: np.ndarray, B: np.ndarray, tol: float = 1e-10) -> int:
    """Rank of the balanced Kalman matrix [B, AB, ..., A^(n-1) B] (cross-check of PBH)."""
    n = A.shape[0]
    S = STATE_SCALES if n == N_X1 else np.ones(n)
    T = INPUT_SCALES if n == N_X1 and B.shape[1] == N_U1 else np.ones(B.shape[1])
    A_s = A * S[None, :] / S[:, None]
    B_s = B * T[None, :] / S[:, None]
    blocks = [B_s]
    for _ in range(n - 1):
        blocks.append(A_s @ blocks[-1])
    Qc = np.hstack(blocks)
    Qc = Qc / np.linalg.norm(Qc, axis=0, keepdims=True).clip(1e-300)
    sv = np.linalg.svd(Qc, compute_uv=False)
    return int(np.sum(sv > tol * sv[0]))


def stability_report(
    equilibrium: GlideEquilibrium, params: AirshipParameters = TABLE1,
    unstable_tol: float = 1e-6,
) -> dict:
    """Eigenvalues and controllability of eq (51) at ``equilibrium``.

    Keys: ``eigenvalues`` ([re, im] pairs, decreasing real part), ``max_real_part`` (>= 0:
    the integrators give 0, see the module doc), ``unstable`` (an eigenvalue with real part
    > ``unstable_tol`` [1/s], the open right half-plane; finite-difference error of the zero
    eigenvalues is ~1e-8), ``zero_eigenvalues`` (algebraic multiplicity of 0 within
    ``unstable_tol``), ``controllability_rank`` (PBH, :func:`controllability_rank`).
    """
    A, B = linearize(equilibrium, params)
    eig = np.linalg.eigvals(A)
    eig = eig[np.lexsort((-eig.imag, -eig.real))]
    return {
        "eigenvalues": [[float(e.real), float(e.imag)] for e in eig],
        "max_real_part": float(eig.real.max()),
        "unstable": bool(eig.real.max() > unstable_tol),
        "zero_eigenvalues": int(np.sum(np.abs(eig) <= unstable_tol)),
        "controllability_rank": controllability_rank(A, B),
    }
