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

"""Laguerre networks: orthonormality and the pulse special case."""

from auv_mpc_ros.core.laguerre import (
    continuous_laguerre, discrete_laguerre, discrete_laguerre_sequence)
import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_lyapunov


@pytest.mark.parametrize('pole', [0.0, 0.3, 0.8])
def test_discrete_network_is_orthonormal(pole):
    sequence = discrete_laguerre_sequence(pole, 6, 2000)
    np.testing.assert_allclose(sequence.T @ sequence, np.eye(6), atol=1e-12)


def test_zero_pole_gives_unit_pulses():
    np.testing.assert_array_equal(discrete_laguerre_sequence(0.0, 4, 6),
                                  np.vstack([np.eye(4), np.zeros((2, 4))]))


def test_first_discrete_function_is_a_geometric_sequence():
    pole = 0.6
    sequence = discrete_laguerre_sequence(pole, 3, 10)
    np.testing.assert_allclose(sequence[:, 0], np.sqrt(1 - pole ** 2) * pole ** np.arange(10))


@pytest.mark.parametrize('pole', [0.2, 1.0, 3.0])
def test_continuous_network_is_orthonormal(pole):
    A_p, L0 = continuous_laguerre(pole, 5)
    gram = solve_continuous_lyapunov(A_p, -np.outer(L0, L0))
    np.testing.assert_allclose(gram, np.eye(5), atol=1e-12)


def test_first_continuous_function_is_sqrt_2p_exp_minus_pt():
    A_p, L0 = continuous_laguerre(0.7, 3)
    t = 1.3
    assert np.isclose((expm(A_p * t) @ L0)[0], np.sqrt(1.4) * np.exp(-0.7 * t))


@pytest.mark.parametrize('call', [lambda: discrete_laguerre(1.0, 3),
                                  lambda: discrete_laguerre(-0.1, 3),
                                  lambda: discrete_laguerre(0.5, 0),
                                  lambda: continuous_laguerre(0.0, 3),
                                  lambda: continuous_laguerre(1.0, 0)])
def test_bad_network_parameters_raise_value_error(call):
    with pytest.raises(ValueError):
        call()
