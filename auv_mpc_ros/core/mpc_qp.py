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
The constrained QP of a Laguerre MPC: its rows over the horizon, whitened, and its solves.

With the context c = [x; x_m(k); u(k-1)] (the augmented state, the measured
model state and the input applied), every input, rate and soft state limit
over the horizon is a row of G eta <= h0 + H c on the Laguerre coefficients
eta.  The QP is solved in z = [eps; xi], xi = U eta with Omega = U^T U (so its
Hessian is the identity), by DAQP warm-started with the previous active set;
its fallback keeps the hard rows (input magnitude and rate) only, always
feasible.
"""

import math
from typing import Sequence, Tuple

import numpy as np

from .control_law import InputLimits, StateLimit
from .design import MpcDesign
from .models import LinearModel
from .qp import INFINITY, solve_qp


class MpcQp:
    """The constraints of one Laguerre MPC and the two QPs that meet them."""

    def __init__(self, model: LinearModel, design: MpcDesign, limits: InputLimits,
                 state_limits: Sequence[StateLimit], prediction: Tuple[np.ndarray, ...]):
        """
        Precompute G eta <= h0 + H [x; x_m; u_prev] for all constraints, and the QPs.

        :param model: continuous-time model of the subsystem (its state names and count).
        :param design: the unconstrained law (its eta gain and Omega factor).
        :param limits: input magnitude and rate limits.
        :param state_limits: soft state limits over the prediction horizon.
        :param prediction: (rates, free, forced) at the samples m = 1 .. Np (see
            :meth:`~auv_mpc_ros.core.controller.Controller._sampled_prediction`).
        """
        n_m = model.n_states
        n, terms = design.A.shape[0], design.terms
        rates, free, forced = prediction
        #: Delta u(k) = first_move @ eta: the move applied now.
        self.first_move = rates[0]
        Np = rates.shape[0]
        context = n + n_m + 1  # the right-hand side depends on [x; x_m; u_prev]
        rate_rows = np.vstack([rates, -rates])
        rate_rhs = np.full(2 * Np, limits.rate)
        cumulative = np.cumsum(rates, axis=0)
        input_rows = np.vstack([cumulative, -cumulative])
        input_rhs = np.concatenate([np.full(Np, limits.upper),
                                    np.full(Np, -limits.lower)])
        input_context = np.zeros((2 * Np, context))
        input_context[:Np, -1] = -1.0
        input_context[Np:, -1] = 1.0
        rows, rhs, contexts, slack_of_row = [rate_rows, input_rows], [rate_rhs, input_rhs], \
            [np.zeros((2 * Np, context)), input_context], [np.full(4 * Np, -1)]
        for slack, limit in enumerate(state_limits):
            s = model.state_index(limit.state)
            for sign, bound in ((1.0, limit.upper), (-1.0, -limit.lower)):
                if not math.isfinite(bound):
                    continue
                samples = free.shape[0]
                if limit.first_sample > samples:
                    raise ValueError(f'state limit on {limit.state!r} starts at sample '
                                     f'{limit.first_sample}, beyond the prediction horizon')
                window = slice(limit.first_sample - 1, samples)
                count = samples - limit.first_sample + 1
                row_context = np.zeros((count, context))
                row_context[:, :n] = -sign * free[window, s, :]
                row_context[:, n + s] = -sign
                rows.append(sign * forced[window, s, :])
                rhs.append(np.full(count, bound))
                contexts.append(row_context)
                slack_of_row.append(np.full(count, slack))
        self._G = np.vstack(rows)
        #: Constant part h0 and context matrix H of the right-hand side.
        self.h0 = np.concatenate(rhs)
        self.H = np.vstack(contexts)
        # Margin of the unconstrained optimum eta = -E x, in one product with the context:
        # h - G eta = h0 + (H + G [E 0 0]) [x; x_m; u_prev] (negative where violated).
        eta_context = np.zeros((terms, context))
        eta_context[:, :n] = design.eta_gain
        #: One product gives the unconstrained move -K_mpc x (row 0) and every margin - h0.
        self.step_matrix = np.vstack([-(self.first_move @ eta_context)[None, :],
                                      self.H + self._G @ eta_context])
        #: Length of the context [x; x_m; u_prev].
        self.context_size = context
        slack_of_row = np.concatenate(slack_of_row)
        # Whitened QP in z = [eps; xi] with xi = U eta (so the Hessian is the identity).
        # The slacks keep their own scale (rows -eps, cost rho eps^2 + rho eps): rescaling
        # them to unit cost (rows -s / sqrt(rho)) makes DAQP's infeasibility test trip
        # on the 1e-4 coefficients, even with its proximal iteration.
        n_slack = len(state_limits)
        U = design.omega_factor
        from scipy.linalg import solve_triangular
        G_xi = solve_triangular(U, self._G.T, trans='T').T
        slack_block = np.zeros((self._G.shape[0], n_slack))
        for slack in range(n_slack):
            slack_block[slack_of_row == slack, slack] = -1.0
        self._qp_A = np.ascontiguousarray(np.hstack([slack_block, G_xi]))
        penalties = np.array([limit.penalty for limit in state_limits])
        self._qp_H = np.diag(np.concatenate([penalties, np.ones(terms)]))
        self._qp_f_slack = penalties
        self._qp_linear = U @ design.eta_gain
        self._qp_blower = np.concatenate([np.zeros(n_slack),
                                          np.full(self._G.shape[0], -INFINITY)])
        self._n_slack = n_slack
        # Fallback QP with the hard rows only (input magnitude and rate): always feasible.
        hard = slack_of_row == -1
        self._hard_H = np.eye(terms)
        self._hard_A = np.ascontiguousarray(G_xi[hard])
        self._hard_rows = hard
        self._hard_blower = np.full(int(hard.sum()), -INFINITY)
        self._omega_factor_inverse = solve_triangular(U, np.eye(terms))
        self.forget_active_set()

    def forget_active_set(self) -> None:
        """Start the next solve cold (no warm-start active set)."""
        self.sense = np.zeros(self._qp_blower.size, dtype=np.int32)

    def solve(self, x: np.ndarray, h: np.ndarray):
        """Solve the full QP; return (eta, active count, max slack) or None on failure."""
        f = np.concatenate([self._qp_f_slack, self._qp_linear @ x])
        bupper = np.concatenate([np.full(self._n_slack, INFINITY), h])
        solution = solve_qp(self._qp_H, f, self._qp_A, bupper, self._qp_blower, self.sense)
        if solution is None:
            self.sense[:] = 0
            return None
        z, active = solution
        self.sense = active.astype(np.int32)
        slack = z[:self._n_slack]
        eta = self._omega_factor_inverse @ z[self._n_slack:]
        return eta, int(active.sum()), float(slack.max()) if slack.size else 0.0

    def solve_input_limited(self, x: np.ndarray, h: np.ndarray):
        """Solve with the input magnitude and rate rows only; (eta, active count) or None."""
        solution = solve_qp(self._hard_H, self._qp_linear @ x, self._hard_A,
                            h[self._hard_rows], self._hard_blower, None)
        if solution is None:
            return None
        xi, active = solution
        return self._omega_factor_inverse @ xi, int(active.sum())
