# Copyright 2026 The auv_mpc_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Laguerre MPC design: the matrices Omega and Psi, the gain K_mpc and the closed loop.

For both forms the predicted cost over the horizon, as a function of the
Laguerre coefficients eta and the augmented state x, is

    J = eta^T Omega eta + 2 eta^T Psi x + constant,

so the unconstrained optimum is eta = -Omega^-1 Psi x and the receding-horizon
law uses only its first move, Delta u = L(0)^T eta = -K_mpc x with
K_mpc = L(0)^T Omega^-1 Psi (the paper's section 3; Wang 2009, ch. 3 and 6).
"""

from dataclasses import dataclass
import enum
from typing import Optional

import numpy as np

from .laguerre import continuous_laguerre, discrete_laguerre
from .models import augment_continuous, augment_discrete, LinearModel

# scipy.linalg (~0.1 s to import) is imported where used: a run started from the autopilot
# cache (core/autopilot_cache.py) designs nothing and never needs it.


class DesignForm(enum.Enum):
    """Time domain of a design: sampled (Delta u moves) or continuous (u' trajectory)."""

    DISCRETE = 'discrete'
    CONTINUOUS = 'continuous'


@dataclass(frozen=True)
class MpcDesign:
    """
    Result of a Laguerre MPC design on an integrator-augmented model.

    ``A, B, C`` are the augmented matrices, ``Q`` (augmented state) and
    ``R`` (per Laguerre coefficient) the weights, ``horizon`` the prediction
    horizon (samples for a discrete design, seconds for a continuous one),
    ``K_mpc`` the state-feedback gain and ``closed_loop_eigenvalues`` those of
    A - B K_mpc (inside the unit circle / left half-plane when stable).
    ``eta_gain`` = Omega^-1 Psi (so eta = -eta_gain x) and ``omega_factor`` is
    the upper-triangular U with Omega = U^T U, used to whiten the constrained QP.
    """

    form: DesignForm
    model: LinearModel
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    R: float
    pole: float
    terms: int
    horizon: float
    A_laguerre: np.ndarray
    L0: np.ndarray
    Omega: np.ndarray
    Psi: np.ndarray
    K_mpc: np.ndarray
    closed_loop_eigenvalues: np.ndarray
    eta_gain: np.ndarray
    omega_factor: np.ndarray

    @property
    def is_stable(self) -> bool:
        """Tell whether every closed-loop eigenvalue is strictly stable."""
        if self.form is DesignForm.DISCRETE:
            return bool(np.all(np.abs(self.closed_loop_eigenvalues) < 1.0))
        return bool(np.all(self.closed_loop_eigenvalues.real < 0.0))

    @property
    def omega_condition_number(self) -> float:
        """Return the 2-norm condition number of Omega."""
        return float(np.linalg.cond(self.Omega))


def _weights(C: np.ndarray, Q: Optional[np.ndarray], R: float) -> np.ndarray:
    if not R > 0.0:
        raise ValueError(f'the input-rate weight R must be positive, got {R}')
    n = C.shape[1]
    Q = C.T @ C if Q is None else np.asarray(Q, dtype=float)
    if Q.shape != (n, n) or not np.allclose(Q, Q.T):
        raise ValueError(f'Q must be a symmetric {n}x{n} matrix')
    if np.linalg.eigvalsh(Q).min() < -1e-12 * max(1.0, np.abs(Q).max()):
        raise ValueError('Q must be positive semi-definite')
    return Q


def _square_root(Q: np.ndarray) -> np.ndarray:
    """Rows W with W^T W = Q (rank-revealing, so C^T C gives W = C up to sign)."""
    values, vectors = np.linalg.eigh(Q)
    keep = values > 1e-12 * max(1.0, values.max())
    return np.sqrt(values[keep])[:, None] * vectors[:, keep].T


@dataclass(frozen=True)
class DiscretePrediction:
    """
    Stacked predictions of a discrete design over the horizon m = 1 .. Np.

    ``state_free[m-1]`` = A^m (n, n) and ``state_forced[m-1]`` = phi(m)^T (n, N),
    so that x(k+m|k) = A^m x(k) + phi(m)^T eta; ``rates`` holds L(i)^T for
    i = 0 .. Np-1 so that Delta u(k+i) = rates[i] @ eta.
    """

    state_free: np.ndarray
    state_forced: np.ndarray
    rates: np.ndarray


def discrete_prediction(A: np.ndarray, B: np.ndarray, A_l: np.ndarray, L0: np.ndarray,
                        horizon: int) -> DiscretePrediction:
    """Build the predictions x(k+m|k) of the augmented model for m = 1 .. ``horizon``."""
    n, terms = A.shape[0], L0.size
    state_free = np.empty((horizon, n, n))
    state_forced = np.empty((horizon, n, terms))
    rates = np.empty((horizon, terms))
    power, forced, L = np.eye(n), np.zeros((n, terms)), L0.copy()
    for m in range(horizon):
        rates[m] = L
        forced = A @ forced + B @ L[None, :]
        power = A @ power
        state_free[m], state_forced[m] = power, forced
        L = A_l @ L
    return DiscretePrediction(state_free, state_forced, rates)


def _finish(form, model, A, B, C, Q, R, pole, terms, horizon, A_l, L0, Omega, Psi,
            gain_matrix, omega_factor) -> MpcDesign:
    K_mpc = (L0 @ gain_matrix)[None, :]
    eigenvalues = np.linalg.eigvals(A - B @ K_mpc)
    return MpcDesign(form=form, model=model, A=A, B=B, C=C, Q=Q, R=R, pole=pole, terms=terms,
                     horizon=horizon, A_laguerre=A_l, L0=L0, Omega=Omega, Psi=Psi,
                     K_mpc=K_mpc, closed_loop_eigenvalues=eigenvalues, eta_gain=gain_matrix,
                     omega_factor=omega_factor)


def design_discrete(model: LinearModel, pole: float, terms: int, horizon: int,
                    R: float, Q: Optional[np.ndarray] = None) -> MpcDesign:
    """
    Discrete Laguerre MPC (DMPC) on the Delta-augmented model of a sampled ``model``.

    J = sum_{m=1}^{Np} x(k+m)^T Q x(k+m) + R eta^T eta, with Delta u(k+i) = L(i)^T eta.
    Omega and Psi are formed from the stacked prediction matrix S by QR
    (Omega = S^T S, Psi = S^T F), never by normal equations, because Omega of the
    depth model is ill-conditioned (~1e8).  With pole = 0 and N = Nc this is
    classic DMPC with control horizon Nc.

    :param model: a discrete model (``model.discretise(Ts)``).
    :param pole: Laguerre pole a in [0, 1).
    :param terms: number of Laguerre terms N.
    :param horizon: prediction horizon Np in samples (>= 1).
    :param R: weight on the Laguerre coefficients (i.e. on sum Delta u^2).
    :param Q: weight on the augmented state; default C^T C (output error only).
    """
    if horizon < 1:
        raise ValueError(f'prediction horizon must be >= 1 sample, got {horizon}')
    A, B, C = augment_discrete(model)
    Q = _weights(C, Q, R)
    A_l, L0 = discrete_laguerre(pole, terms)
    prediction = discrete_prediction(A, B, A_l, L0, horizon)
    W = _square_root(Q)
    S = np.vstack([np.einsum('rn,mnj->mrj', W, prediction.state_forced).reshape(-1, terms),
                   np.sqrt(R) * np.eye(terms)])
    F = np.vstack([np.einsum('rn,mnk->mrk', W, prediction.state_free).reshape(-1, A.shape[0]),
                   np.zeros((terms, A.shape[0]))])
    from scipy.linalg import qr, solve_triangular
    Q_s, R_s = qr(S, mode='economic')
    gain_matrix = solve_triangular(R_s, Q_s.T @ F)
    return _finish(DesignForm.DISCRETE, model, A, B, C, Q, R, pole, terms, horizon, A_l, L0,
                   S.T @ S, S.T @ F, gain_matrix, R_s)


def _exponential_gramian(G: np.ndarray, weight: np.ndarray, duration: float) -> np.ndarray:
    """
    Exact W = int_0^T e^{G^T t} weight e^{G t} dt.

    Van Loan's block exponential is used over a short base interval only (its
    e^{-G^T t} block loses all precision over long horizons when G has fast
    stable modes), then the interval is doubled: W(2t) = W(t) + e^{G^T t} W(t) e^{G t}.
    """
    d = G.shape[0]
    doublings = max(0, int(np.ceil(np.log2(max(np.abs(G).sum(axis=0).max() * duration, 1e-300)
                                           / 0.5))))
    step = duration / 2 ** doublings
    van_loan = np.zeros((2 * d, 2 * d))
    van_loan[:d, :d] = -G.T
    van_loan[:d, d:] = weight
    van_loan[d:, d:] = G
    from scipy.linalg import expm
    E = expm(van_loan * step)
    transition = E[d:, d:]
    W = transition.T @ E[:d, d:]
    for _ in range(doublings):
        W = W + transition.T @ W @ transition
        transition = transition @ transition
    return 0.5 * (W + W.T)


def design_continuous(model: LinearModel, pole: float, terms: int, prediction_time: float,
                      R: float, Q: Optional[np.ndarray] = None) -> MpcDesign:
    """
    Continuous-time Laguerre MPC of the paper's eq. (14)-(15).

    J = int_0^Tp x(tau)^T Q x(tau) dtau + R eta^T eta with u'(tau) = L(tau)^T eta.
    The integrals are exact: [x(tau); L(tau)-weighted eta] obeys the linear system
    G = [[A, B L(0)^T], [0, A_p^T]] on w = [x; eta], so the cost is w^T W w with
    W = int_0^Tp e^{G^T t} H^T Q H e^{G t} dt, obtained from one block matrix
    exponential (Van Loan, 1978) and interval doubling.

    :param model: a continuous-time model.
    :param pole: Laguerre pole p > 0 (1/s).
    :param terms: number of Laguerre terms N.
    :param prediction_time: prediction horizon Tp (s).
    :param R: weight on the Laguerre coefficients (i.e. on int u'^2 dt).
    :param Q: weight on the augmented state; default C^T C.
    """
    if not prediction_time > 0.0:
        raise ValueError(f'prediction time must be positive, got {prediction_time}')
    A, B, C = augment_continuous(model)
    Q = _weights(C, Q, R)
    A_p, L0 = continuous_laguerre(pole, terms)
    n = A.shape[0]
    d = n + terms
    G = np.zeros((d, d))
    G[:n, :n] = A
    G[:n, n:] = B @ L0[None, :]
    G[n:, n:] = A_p.T
    weight = np.zeros((d, d))
    weight[:n, :n] = Q
    W = _exponential_gramian(G, weight, prediction_time)
    Omega = W[n:, n:] + R * np.eye(terms)
    Psi = W[n:, :n]
    gain_matrix = np.linalg.solve(Omega, Psi)
    from scipy.linalg import cholesky
    return _finish(DesignForm.CONTINUOUS, model, A, B, C, Q, R, pole, terms, prediction_time,
                   A_p, L0, Omega, Psi, gain_matrix, cholesky(Omega))
