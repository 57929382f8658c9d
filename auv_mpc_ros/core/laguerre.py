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
Laguerre function networks for parameterising MPC input trajectories.

Reference: Liuping Wang, *Model Predictive Control System Design and
Implementation Using MATLAB*, Springer 2009, sections 3.1 and 6.2.

A Laguerre network parameterises a decaying input-rate trajectory with N
coefficients eta: Delta u(k) = L(k)^T eta (discrete) or u'(t) = L(t)^T eta
(continuous).  Both networks are orthonormal, so the input-rate energy of the
whole trajectory is eta^T eta.
"""

from typing import Tuple

import numpy as np


def discrete_laguerre(pole: float, terms: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Discrete Laguerre network L(k+1) = A_l L(k) with pole ``a`` (0 <= a < 1).

    :param pole: the Laguerre pole a; a = 0 gives pulses, i.e. classic DMPC moves.
    :param terms: number of functions N (>= 1).
    :return: (A_l, L(0)) with shapes (N, N) and (N,).
    """
    if not 0.0 <= pole < 1.0:
        raise ValueError(f'discrete Laguerre pole must satisfy 0 <= a < 1, got {pole}')
    if terms < 1:
        raise ValueError(f'need at least one Laguerre term, got {terms}')
    beta = 1.0 - pole ** 2
    powers = (-pole) ** np.arange(terms)
    A_l = pole * np.eye(terms)
    for i in range(1, terms):
        A_l[i, :i] = beta * powers[:i][::-1]
    return A_l, np.sqrt(beta) * powers


def discrete_laguerre_sequence(pole: float, terms: int, length: int) -> np.ndarray:
    """Rows L(0)^T ... L(length-1)^T of the discrete network, shape (length, N)."""
    A_l, L = discrete_laguerre(pole, terms)
    sequence = np.empty((length, terms))
    for k in range(length):
        sequence[k] = L
        L = A_l @ L
    return sequence


def continuous_laguerre(pole: float, terms: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Continuous Laguerre network L'(t) = A_p L(t) with pole p > 0 (1/s).

    :return: (A_p, L(0)): A_p lower triangular with -p on the diagonal and -2p
        below it, L(0) = sqrt(2p) [1, ..., 1].
    """
    if not pole > 0.0:
        raise ValueError(f'continuous Laguerre pole must be positive, got {pole}')
    if terms < 1:
        raise ValueError(f'need at least one Laguerre term, got {terms}')
    A_p = -pole * np.eye(terms) - 2.0 * pole * np.tril(np.ones((terms, terms)), -1)
    return A_p, np.sqrt(2.0 * pole) * np.ones(terms)
