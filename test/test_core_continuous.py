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

"""The paper's continuous-time Laguerre MPC flown at Ts: design, sampled constraints, flight."""

import math

from auv_mpc_ros.core.autopilot import AXES, build_axis_controller, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.continuous import ContinuousController
from auv_mpc_ros.core.control_law import InputLimits, StateLimit, StepStatus
from auv_mpc_ros.core.controller import MpcSettings
from auv_mpc_ros.core.design import design_continuous
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.models import LinearModel, speed_model
from auv_mpc_ros.core.simulation import run_scenario
import numpy as np
import pytest

PARAMS = load_params()
INTEGRATOR = LinearModel(A=[[0.0]], B=[[1.0]], C=[[1.0]], state_names=('x',), input_name='u',
                         output_name='x', state_units=('m',), input_unit='m/s')


def _continuous(params, **section):
    flown = {node: dict(values) for node, values in params.items()}
    for axis in AXES:
        flown[node_name(axis)]['mpc.form'] = 'continuous'
        flown[node_name(axis)].update(section)
    return flown


def test_sampled_prediction_of_an_integrator_is_the_analytic_one():
    # x' = u, one Laguerre term u'(tau) = sqrt(2p) e^{-p tau} eta: x(tau) - x(0) =
    # x'(0) tau + sqrt(2p) / p (tau - (1 - e^{-p tau}) / p) eta.
    pole, period = 0.7, 0.2
    controller = ContinuousController(
        INTEGRATOR, MpcSettings(sample_time=period, laguerre_terms=1, prediction_horizon=1),
        InputLimits(-1.0, 1.0, 0.5), pole=pole, prediction_time=4.0,
        input_constraint_samples=20)
    rates, free, forced = controller._sampled_prediction()
    assert rates.shape == (20, 1) and free.shape == (20, 1, 2) and forced.shape == (20, 1, 1)
    tau = period * np.arange(1, 21)
    gain = math.sqrt(2.0 * pole)
    np.testing.assert_allclose(free[:, 0, 0], tau, rtol=1e-10)
    np.testing.assert_allclose(free[:, 0, 1], 0.0, atol=1e-12)  # y - r does not move x
    np.testing.assert_allclose(forced[:, 0, 0],
                               gain / pole * (tau - (1.0 - np.exp(-pole * tau)) / pole),
                               rtol=1e-9)
    np.testing.assert_allclose(rates[:, 0], period * gain * np.exp(-pole * (tau - period)),
                               rtol=1e-10)


def test_unconstrained_move_is_ts_times_the_papers_eq_15():
    settings = MpcSettings(sample_time=0.2, laguerre_terms=3, input_rate_weight=0.5)
    controller = ContinuousController(INTEGRATOR, settings, InputLimits(-10.0, 10.0, 5.0),
                                      pole=1.0, prediction_time=10.0)
    design = design_continuous(INTEGRATOR, 1.0, 3, 10.0, R=0.5)
    np.testing.assert_allclose(controller.design.K_mpc, design.K_mpc)
    controller.step([0.0], 0.0, applied_input=0.0)
    result = controller.step([0.02], 0.3)  # x' ~ 0.02 / 0.2 = 0.1, y - r = -0.28
    x = np.array([0.1, 0.02 - 0.3])
    assert result.status is StepStatus.UNCONSTRAINED
    assert result.input == pytest.approx(-0.2 * float((design.K_mpc @ x)[0]), rel=1e-9)


def test_constraints_hold_on_the_sampled_trajectory():
    # A large step drives the unconstrained move past the rate limit: the QP takes over.
    limits = InputLimits(-1.0, 1.0, 0.05)
    controller = ContinuousController(
        INTEGRATOR, MpcSettings(sample_time=0.2, laguerre_terms=4, input_rate_weight=0.01),
        limits, state_limits=[StateLimit('x', -2.0, 2.0)], pole=1.0, prediction_time=6.0)
    inputs, x, statuses = [0.0], 0.0, set()
    for _ in range(150):
        result = controller.step([x], 5.0, applied_input=inputs[-1])
        statuses.add(result.status)
        x += 0.2 * result.input
        inputs.append(result.input)
    assert StepStatus.CONSTRAINED in statuses and StepStatus.FALLBACK not in statuses
    assert np.all(np.abs(np.diff(inputs)) <= limits.rate + 1e-12)
    assert max(abs(u) for u in inputs) <= 1.0
    assert x == pytest.approx(2.0, abs=0.05)  # held at the state limit, short of r = 5


def test_continuous_law_flies_the_remus100_survey_within_its_limits():
    params = _continuous(PARAMS)
    trajectory = run_scenario('survey', 'remus100', params)
    metrics = trajectory_metrics(trajectory, params_limits(params))
    for axis in AXES:
        assert metrics[axis].settling_time is not None, axis
        assert metrics[axis].input_violations == metrics[axis].rate_violations == 0
    assert abs(trajectory.output('depth')[-1] - 30.0) < 0.1
    assert metrics['depth'].state_peak < PARAMS['depth_controller']['limits.pitch_max'] + 0.01


def test_mpc_form_selects_the_law_and_bad_values_are_named():
    params = _continuous(PARAMS)['depth_controller']
    assert isinstance(build_axis_controller('depth', params).controller, ContinuousController)
    with pytest.raises(ValueError, match='mpc.form'):
        build_axis_controller('depth', {**params, 'mpc.form': 'laplace'})
    with pytest.raises(ValueError, match='prediction time'):
        build_axis_controller('depth', {**params, 'continuous.prediction_time': 0.05})
    missing = {k: v for k, v in params.items() if k != 'continuous.laguerre_pole'}
    with pytest.raises(ValueError, match='continuous.laguerre_pole'):
        build_axis_controller('depth', missing)


@pytest.mark.parametrize('samples, arrived', [(5, True), (50, False)])
def test_input_limits_on_the_near_future_keep_a_thrust_step_down_moving(samples, arrived):
    # Speed 1.54 -> 1.0 m/s near the thrust floor: with the input limits on every sample
    # of Tp the best plan starts with u'(0) ~ 0, and replanned each period it stalls.
    model = speed_model().select(['u'])
    a, b = -model.A[0, 0], model.B[0, 0]
    speed, thrust = 1.54, a * 1.54 / b  # in trim
    # As on remus100: the lowest thrust 4.25 N below the trim, the new trim above it.
    limits = InputLimits(thrust - 4.25, thrust + 6.75, 2.0)
    controller = ContinuousController(
        model, MpcSettings(sample_time=0.2, laguerre_terms=5, input_rate_weight=0.01),
        limits, pole=1.0, prediction_time=10.0, input_constraint_samples=samples)
    controller.reset(thrust)
    for _ in range(50):  # 10 s
        thrust = controller.step([speed], 1.0).input
        assert limits.lower <= thrust <= limits.upper
        trim_speed = thrust * b / a  # exact step of u' = -a u + b thrust over 0.2 s
        speed = trim_speed + (speed - trim_speed) * math.exp(-a * 0.2)
    if arrived:
        assert abs(speed - 1.0) < 0.05
    else:
        assert speed > 1.4
