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
The MPC's quadratic programs, solved with DAQP (a dual active-set solver).

:func:`solve_qp` retries a (falsely) infeasible report with DAQP's proximal-point
iteration and never raises: a control step falls back on ``None``.
"""

from typing import Optional

import daqp
import numpy as np

#: DAQP's "infinite" bound.
INFINITY = 1e30
_DAQP_OPTIMAL = 1
_DAQP_INFEASIBLE = -1
#: DAQP's proximal regularisation for the retry of a (falsely) infeasible QP.
_PROXIMAL = 1e-6


def solve_qp(H: np.ndarray, f: np.ndarray, A: np.ndarray, bupper: np.ndarray,
             blower: np.ndarray, sense: Optional[np.ndarray] = None):
    """
    Solve min 1/2 z^T H z + f^T z s.t. blower <= [z_bounds; A z] <= bupper with DAQP.

    DAQP's dual active-set iteration can declare a degenerate problem infeasible
    (exit flag -1): with the fin at its limit dozens of input rows are active at
    once, and the state-limit rows of the unstable prediction are nearly parallel.
    The slack problems of :class:`Controller` are feasible by construction, so an
    infeasibility report is retried with DAQP's proximal-point iteration
    (``eps_prox``), which converges to the same, exact solution.  Returns
    (z, active-set mask) or None; never raises.

    :param sense: DAQP constraint types / warm-start active set, or None.
    """
    for settings in ({}, {'eps_prox': _PROXIMAL}):
        try:
            z, _, exitflag, info = daqp.solve(H, f, A, bupper, blower, sense, **settings)
        except Exception:  # noqa: B902 - a solver error must never escape a control step
            return None
        if exitflag == _DAQP_OPTIMAL and np.all(np.isfinite(z)):
            return z, np.asarray(info['lam']) != 0.0
        if exitflag != _DAQP_INFEASIBLE:
            return None
        sense = None
    return None
