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

"""The classical autopilot: tuning rule, anti-windup, reference model, limits, params."""

import math

from auv_mpc_ros.core.autopilot import AXES, build_axis_controller, node_name
from auv_mpc_ros.core.classical import DepthCascade, HeadingPid, SpeedPi
from auv_mpc_ros.core.classical_tuning import ClassicalSettings, nomoto, second_order_pid
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import InputLimits, StepStatus
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.models import LinearModel, speed_model
from auv_mpc_ros.core.simulation import run_scenario
import numpy as np
import pytest

PARAMS = load_params()
PID = ClassicalSettings(sample_time=0.2, bandwidth=0.8, damping=1.0, anti_windup=True,
                        integral_ratio=0.0)


def _classical(params, axis_overrides=None):
    flown = {node: dict(values) for node, values in params.items()}
    for axis in AXES:
        flown[node_name(axis)]['controller.kind'] = 'classical'
        flown[node_name(axis)].update((axis_overrides or {}).get(axis, {}))
    return flown


def test_nomoto_model_is_t1_plus_t2_minus_t3_and_the_static_gain():
    T1, T2, T3, K = 4.0, 0.5, 0.8, -0.3
    a1, a0 = (T1 + T2) / (T1 * T2), 1.0 / (T1 * T2)
    # A realisation of r / delta = (b1 s + b0) / (s^2 + a1 s + a0) = K (1 + T3 s) / (...):
    b0, b1 = K * a0, K * T3 * a0
    model = LinearModel(A=[[-a1, 1.0, 0.0], [-a0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                        B=[[b1], [b0], [0.0]], C=[[0.0, 0.0, 1.0]],
                        state_names=('r', 'v', 'psi'), input_name='rudder', output_name='psi',
                        state_units=('rad/s', 'm/s', 'rad'), input_unit='rad')
    gain, time_constant = nomoto(model, 'v', 'r')
    assert gain == pytest.approx(K)
    assert time_constant == pytest.approx(T1 + T2 - T3)


@pytest.mark.parametrize('gain, time_constant, restoring', [(1.2, -1.2, 0.0), (0.7, 3.0, 0.5)])
def test_pid_rule_places_the_second_order_poles(gain, time_constant, restoring):
    gains = second_order_pid(gain, time_constant, restoring, PID)
    beta = gain / time_constant
    # y'' = -y'/T - kappa y + beta delta, delta = -(kp y + kd y'): poles at -w (double).
    closed = np.array([[0.0, 1.0],
                       [-restoring - beta * gains.kp, -1.0 / time_constant - beta * gains.kd]])
    np.testing.assert_allclose(np.linalg.eigvals(closed), [-0.8, -0.8], atol=1e-6)
    assert gains.ki == 0.0
    with pytest.raises(ValueError, match='restoring'):
        second_order_pid(gain, time_constant, 1.0, PID)


def test_speed_pi_closed_loop_has_the_design_poles():
    model = speed_model().select(['u'])
    law = SpeedPi(model, PID, InputLimits(0.0, 11.0, 2.0))
    a, b = -model.A[0, 0], model.B[0, 0]
    # u' = -a u + b T, T = -(kp e + ki int e): s^2 + (a + b kp) s + b ki.
    poles = np.roots([1.0, a + b * law.gains.kp, b * law.gains.ki])
    np.testing.assert_allclose(poles, [-0.8, -0.8], atol=1e-6)


def test_classical_laws_hold_their_limits_and_reject_bad_numbers():
    limits = InputLimits(-0.237, 0.237, 0.1)
    law = build_axis_controller('depth', _classical(PARAMS)['depth_controller']).controller
    assert isinstance(law, DepthCascade)
    commands = []
    state = np.zeros(law.model.n_states)
    for _ in range(20):
        result = law.step(state, 100.0, applied_input=0.0)
        commands.append(result.input)
    assert np.all(np.abs(np.diff([0.0] + commands)) <= limits.rate + 1e-12)
    assert max(np.abs(commands)) <= limits.upper
    assert law.pitch_command == pytest.approx(-PARAMS['depth_controller']['limits.pitch_max'])
    held = law.step(np.full(law.model.n_states, math.nan), 100.0)
    assert held.status is StepStatus.FALLBACK and held.input == commands[-1]


def test_heading_reference_model_turns_at_most_at_the_rate_limit():
    params = _classical(PARAMS)['steering_controller']
    law = build_axis_controller('steering', params).controller
    assert isinstance(law, HeadingPid)
    rates = []
    state = np.zeros(law.model.n_states)
    for _ in range(400):
        law.step(state, 1.5, applied_input=0.0)
        rates.append(law.reference[1])
    assert max(rates) == pytest.approx(params['classical.turn_rate_max'])
    assert law.reference[0] == pytest.approx(1.5, abs=1e-3)


def test_anti_windup_settles_the_100_m_step_and_without_it_the_dive_goes_on():
    # The depth integrator sees ~100 m of error through a ~190 s pitch-limited dive.
    results = {}
    for anti_windup in (True, False):
        params = _classical(PARAMS, {'depth': {'classical.anti_windup': anti_windup}})
        trajectory = run_scenario('paper-depth', 'remus100', params)
        results[anti_windup] = (trajectory_metrics(trajectory, params_limits(params))['depth'],
                                trajectory.output('depth'))
    settled, depth = results[True]
    assert settled.settling_time is not None and settled.overshoot < 2.0
    assert abs(depth[-1] - 100.0) < 0.5
    wound, depth = results[False]
    assert wound.settling_time is None
    assert depth[-1] > 120.0 and depth[-1] == depth.max()  # still diving at 300 s


def test_classical_autopilot_flies_the_survey_within_its_limits():
    params = _classical(PARAMS)
    metrics = trajectory_metrics(run_scenario('survey', 'remus100', params),
                                 params_limits(params))
    for axis in AXES:
        assert metrics[axis].settling_time is not None, axis
        assert metrics[axis].input_violations == metrics[axis].rate_violations == 0


def test_classical_params_are_checked_by_name():
    params = _classical(PARAMS)
    with pytest.raises(ValueError, match='controller.kind'):
        build_axis_controller('speed', {**params['speed_controller'],
                                        'controller.kind': 'fuzzy'})
    depth = {k: v for k, v in params['depth_controller'].items()
             if k != 'classical.outer_ratio'}
    with pytest.raises(ValueError, match='classical.outer_ratio'):
        build_axis_controller('depth', depth)
    with pytest.raises(ValueError, match='bandwidth'):
        build_axis_controller('steering', {**params['steering_controller'],
                                           'classical.bandwidth': -1.0})
