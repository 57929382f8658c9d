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

"""Laguerre MPC design against analytic and independent references."""

from auv_mpc_ros.core.autopilot import AXES, controller_from_params, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.design import design_continuous, design_discrete, DesignForm
from auv_mpc_ros.core.models import (
    augment_continuous, augment_discrete, depth_model, speed_model, steering_model)
import numpy as np
import pytest
from scipy.integrate import quad_vec
from scipy.linalg import expm, solve_continuous_are, solve_discrete_are

TS = 0.2
MODELS = {
    'speed': (speed_model().select(['u']), 0.01),
    'steering': (steering_model(), 1.0),
    'depth': (depth_model(), 1.0),
}


def classic_dmpc_gain(model, control_horizon, prediction_horizon, R):
    """Textbook DMPC (Wang 2009, ch. 1): Y = F x + Phi Delta U, first row of the LS gain."""
    A, B, C = augment_discrete(model)
    F = np.vstack([C @ np.linalg.matrix_power(A, i) for i in range(1, prediction_horizon + 1)])
    Phi = np.zeros((prediction_horizon, control_horizon))
    for i in range(prediction_horizon):
        for j in range(min(i + 1, control_horizon)):
            Phi[i, j] = (C @ np.linalg.matrix_power(A, i - j) @ B)[0, 0]
    gain = np.linalg.solve(Phi.T @ Phi + R * np.eye(control_horizon), Phi.T @ F)
    return gain[:1]


@pytest.mark.parametrize('axis', list(MODELS))
def test_zero_pole_laguerre_design_is_classic_dmpc(axis):
    model, R = MODELS[axis]
    discrete = model.discretise(TS)
    design = design_discrete(discrete, pole=0.0, terms=5, horizon=50, R=R)
    reference = classic_dmpc_gain(discrete, 5, 50, R)
    np.testing.assert_allclose(design.K_mpc, reference, rtol=1e-9, atol=1e-9 * np.abs(
        reference).max())


@pytest.mark.parametrize('axis', list(MODELS))
def test_discrete_gain_converges_to_lqr(axis):
    model, R = MODELS[axis]
    discrete = model.discretise(TS)
    A, B, C = augment_discrete(discrete)
    P = solve_discrete_are(A, B, C.T @ C, R * np.eye(1))
    K_lqr = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
    errors = [np.linalg.norm(design_discrete(discrete, pole, terms, horizon, R).K_mpc - K_lqr)
              / np.linalg.norm(K_lqr)
              for pole, terms, horizon in ((0.5, 5, 50), (0.5, 10, 100), (0.5, 20, 200))]
    assert errors[0] > errors[1] > errors[2]
    assert errors[-1] < 1e-3


@pytest.mark.parametrize('axis, settings', [
    ('speed', ((1.0, 3, 10.0), (1.0, 8, 20.0), (1.0, 20, 40.0))),
    ('steering', ((1.0, 5, 10.0), (1.5, 12, 30.0), (2.0, 20, 40.0))),
    ('depth', ((0.5, 8, 20.0), (0.7, 16, 25.0), (0.7, 24, 30.0))),
])
def test_continuous_gain_converges_to_lqr(axis, settings):
    model, R = MODELS[axis]
    A, B, C = augment_continuous(model)
    K_lqr = B.T @ solve_continuous_are(A, B, C.T @ C, R * np.eye(1)) / R
    errors = [np.linalg.norm(design_continuous(model, *s, R=R).K_mpc - K_lqr)
              / np.linalg.norm(K_lqr) for s in settings]
    assert errors[0] > errors[1] > errors[2]
    assert errors[-1] < 1e-3


def test_continuous_omega_and_psi_match_fine_numerical_integration():
    model, R = steering_model(), 0.5
    pole, terms, Tp = 1.2, 3, 4.0
    design = design_continuous(model, pole, terms, Tp, R)
    A, B, Q = design.A, design.B, design.Q
    A_p, L0 = design.A_laguerre, design.L0

    def phi_transpose(tau):
        # phi(tau)^T = int_0^tau e^{A (tau - s)} B L(s)^T ds, by the block exponential.
        n = A.shape[0]
        block = np.zeros((n + terms, n + terms))
        block[:n, :n], block[:n, n:], block[n:, n:] = A, B @ L0[None, :], A_p.T
        return expm(block * tau)[:n, n:]

    def integrand(tau):
        phi_t = phi_transpose(tau)
        return np.concatenate([(phi_t.T @ Q @ phi_t).ravel(),
                               (phi_t.T @ Q @ expm(A * tau)).ravel()])

    values, _ = quad_vec(integrand, 0.0, Tp, epsabs=1e-13, epsrel=1e-12)
    Omega = values[:terms * terms].reshape(terms, terms) + R * np.eye(terms)
    Psi = values[terms * terms:].reshape(terms, A.shape[0])
    np.testing.assert_allclose(design.Omega, Omega, rtol=1e-8)
    np.testing.assert_allclose(design.Psi, Psi, rtol=1e-8, atol=1e-10)


def test_receding_horizon_gain_is_first_laguerre_move_of_the_optimum():
    model, R = MODELS['depth']
    design = design_discrete(model.discretise(TS), 0.5, 5, 50, R)
    x = np.array([0.1, -0.02, 0.3, 0.05, -2.0])
    eta = -np.linalg.solve(design.Omega, design.Psi @ x)
    cost = eta @ design.Omega @ eta + 2 * eta @ design.Psi @ x
    for direction in np.eye(5):
        perturbed = eta + 1e-3 * direction
        assert perturbed @ design.Omega @ perturbed + 2 * perturbed @ design.Psi @ x > cost
    np.testing.assert_allclose(design.L0 @ eta, -(design.K_mpc @ x)[0], rtol=1e-6)


@pytest.mark.parametrize('axis', AXES)
def test_table_ii_designs_from_the_params_file_are_stable(axis):
    controller = controller_from_params(axis, load_params()[node_name(axis)])
    design = controller.design
    assert design.form is DesignForm.DISCRETE
    assert (design.terms, design.horizon, design.model.sample_time) == (5, 50, 0.2)
    assert design.is_stable
    assert np.abs(design.closed_loop_eigenvalues).max() < 1.0


def test_mpc_stabilises_the_open_loop_unstable_depth_model():
    design = design_discrete(depth_model().discretise(TS), 0.5, 5, 50, 1.0)
    open_loop = np.abs(np.linalg.eigvals(design.A))
    assert open_loop.max() > 1.0
    assert design.is_stable


def test_depth_omega_is_ill_conditioned_yet_the_gain_is_accurate():
    design = design_discrete(depth_model().discretise(TS), 0.5, 5, 50, 1.0)
    assert design.omega_condition_number > 1e7
    # QR-based gain vs an extended-precision-free normal-equation solve: same at 1e-6.
    np.testing.assert_allclose(design.eta_gain, np.linalg.solve(design.Omega, design.Psi),
                               rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize('kwargs, message', [
    ({'pole': 1.0, 'terms': 5, 'horizon': 50, 'R': 1.0}, 'pole'),
    ({'pole': 0.5, 'terms': 5, 'horizon': 0, 'R': 1.0}, 'horizon'),
    ({'pole': 0.5, 'terms': 5, 'horizon': 50, 'R': 0.0}, 'weight'),
])
def test_bad_design_parameters_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        design_discrete(depth_model().discretise(TS), **kwargs)


def test_design_needs_the_right_time_domain():
    with pytest.raises(ValueError, match='discrete'):
        design_discrete(depth_model(), 0.5, 5, 50, 1.0)
    with pytest.raises(ValueError, match='continuous'):
        design_continuous(depth_model().discretise(TS), 1.0, 5, 10.0, 1.0)
