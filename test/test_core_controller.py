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

"""Constrained receding-horizon controller on the paper's linear models."""

import math

from auv_mpc_ros.core import qp
from auv_mpc_ros.core.autopilot import controller_from_params, match_plant, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import InputLimits, StateLimit, StepStatus
from auv_mpc_ros.core.controller import Controller, MpcSettings
from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.core.models import depth_model, steering_model
import numpy as np
import pytest

# The paper's models with instantaneous fins (the ``linear`` plant's controllers).
PARAMS = match_plant(load_params(), 'linear')


def run(controller, setpoint, steps, x0=None, disturbance=0.0):
    """Close the loop on the exact ZOH model; return states (steps+1, n) and inputs."""
    model = controller.model.discretise(controller.settings.sample_time)
    x = np.zeros(model.n_states) if x0 is None else np.array(x0, dtype=float)
    states, inputs, results = np.empty((steps + 1, x.size)), np.empty(steps), []
    states[0] = x
    for k in range(steps):
        result = controller.step(x, setpoint)
        inputs[k] = result.input
        results.append(result)
        x = model.A @ x + model.B[:, 0] * (result.input + disturbance)
        states[k + 1] = x
    return states, inputs, results


def settling_time(signal, target, band, period):
    outside = np.flatnonzero(np.abs(signal - target) > band)
    return 0.0 if outside.size == 0 else (outside[-1] + 1) * period


def axis_controller(axis):
    return controller_from_params(axis, PARAMS[node_name(axis)])


def test_depth_step_of_100_m_respects_pitch_fins_and_rate():
    controller = axis_controller('depth')
    states, inputs, results = run(controller, 100.0, 1200)
    z, theta = states[:, 2], states[:, 3]
    limits = controller.limits
    assert abs(z[-1] - 100.0) < 0.01
    assert z.max() < 100.5
    assert np.abs(theta).max() <= 0.349 + 1e-4
    assert np.all(inputs >= limits.lower) and np.all(inputs <= limits.upper)
    assert np.abs(np.diff(np.concatenate([[0.0], inputs]))).max() <= limits.rate + 1e-12
    # Pitch-limited dive at 20 deg: near the physical bound (~190 s for 100 m at 1.54 m/s).
    assert 180.0 < settling_time(z, 100.0, 2.0, 0.2) < 200.0
    assert any(r.status is StepStatus.CONSTRAINED for r in results)


def test_fin_limits_alone_cannot_hold_the_unstable_pitch_mode_on_a_100_m_step():
    # Without the pitch limit over the horizon the fins saturate, pitch runs away and
    # the loop diverges: the state constraint is what makes the big step work.
    params = dict(PARAMS[node_name('depth')], **{'limits.pitch_max': 10.0})
    states, inputs, _ = run(controller_from_params('depth', params), 100.0, 1200)
    assert np.abs(states[:, 3]).max() > 10.0
    assert np.abs(inputs).max() == pytest.approx(0.237)


def test_heading_step_of_one_radian_settles_within_fin_limits():
    controller = axis_controller('steering')
    states, inputs, _ = run(controller, 1.0, 300)
    assert abs(states[-1, 2] - 1.0) < 1e-3
    assert states[:, 2].max() < 1.0 + 0.05
    assert np.abs(inputs).max() <= 0.237 + 1e-12
    assert settling_time(states[:, 2], 1.0, 0.02, 0.2) < 20.0


def test_speed_step_to_one_metre_per_second_on_the_absolute_speed_model():
    controller = axis_controller('speed')
    states, inputs, _ = run(controller, 1.0, 400)
    assert abs(states[-1, 0] - 1.0) < 1e-3
    assert states[:, 0].max() < 1.02
    assert np.all(inputs >= 0.0) and np.all(inputs <= 11.0)
    # Steady thrust balances the linear drag: (1 - t_p) T = R u.
    assert math.isclose(inputs[-1], 4.99 / 0.9, rel_tol=1e-3)


@pytest.mark.parametrize('axis, setpoint, disturbance, output', [
    ('depth', 10.0, 0.03, 2), ('steering', 0.5, -0.05, 2), ('speed', 1.2, -1.0, 0)])
def test_constant_input_disturbance_leaves_no_steady_state_error(axis, setpoint, disturbance,
                                                                 output):
    controller = axis_controller(axis)
    states, inputs, _ = run(controller, setpoint, 1500, disturbance=disturbance)
    assert abs(states[-1, output] - setpoint) < 1e-4
    # The controller has learnt to cancel the disturbance.
    assert abs(inputs[-1] + disturbance - run(axis_controller(axis), setpoint, 1500)[1][-1]) < 1e-3


def test_heading_error_is_wrapped_across_plus_minus_pi():
    controller = axis_controller('steering')
    near = controller.step([0.0, 0.0, math.pi - 0.05], -math.pi + 0.05)
    controller.reset()
    far = controller.step([0.0, 0.0, 0.0], 0.1)
    # 0.1 rad the short way round (from +pi-0.05 to -pi+0.05): same push as a 0.1 rad step.
    assert math.isclose(near.input, far.input, rel_tol=1e-6)
    start = [0.0, 0.0, math.pi - 0.05]
    states, _, _ = run(axis_controller('steering'), -math.pi + 0.05, 200, x0=start)
    assert abs(wrap_angle(states[-1, 2] - (-math.pi + 0.05))) < 1e-3
    assert np.abs(states[:, 2] - states[0, 2]).max() < 0.2  # never turned the long way


def test_wrap_angle_range():
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert math.isclose(wrap_angle(3 * math.pi / 2), -math.pi / 2)


def test_non_finite_state_or_setpoint_holds_the_input_without_raising():
    controller = axis_controller('depth')
    first = controller.step([0.0, 0.0, 0.0, 0.0], 10.0)
    for state, setpoint in (([np.nan, 0, 0, 0], 10.0), ([0, 0, 0, 0], math.inf)):
        result = controller.step(state, setpoint)
        assert result.status is StepStatus.FALLBACK
        assert result.input == first.input
        assert 'non-finite' in result.message


def test_solver_failure_falls_back_to_the_saturated_law(monkeypatch):
    def broken_solver(*args, **kwargs):
        raise RuntimeError('solver exploded')

    monkeypatch.setattr(qp.daqp, 'solve', broken_solver)
    controller = axis_controller('depth')
    result = controller.step([0.0, 0.0, 0.0, 0.0], 100.0)
    assert result.status is StepStatus.FALLBACK
    assert 'QP solver failed' in result.message
    assert abs(result.input) <= controller.limits.rate
    assert controller.limits.lower <= result.input <= controller.limits.upper


def test_reset_gives_a_bumpless_start_from_the_actuator_position():
    controller = axis_controller('steering')
    run(controller, 1.0, 50)
    controller.reset()
    result = controller.step([0.0, 0.0, 0.0], 1.0, applied_input=0.2)
    assert abs(result.input - 0.2) <= controller.limits.rate + 1e-12


def test_unconstrained_steps_apply_the_k_mpc_law():
    controller = axis_controller('steering')
    controller.step([0.0, 0.0, 0.0], 0.0)
    state = np.array([0.001, 0.0005, 0.002])
    x = controller.augmented_state(state, 0.0)
    result = controller.step(state, 0.0)
    assert result.status is StepStatus.UNCONSTRAINED
    assert math.isclose(result.input, -(controller.design.K_mpc @ x)[0], rel_tol=1e-9)


@pytest.mark.parametrize('make, message', [
    (lambda: InputLimits(1.0, -1.0, 0.1), 'lower < upper'),
    (lambda: InputLimits(-1.0, 1.0, 0.0), 'rate'),
    (lambda: StateLimit('theta', 0.3, -0.3), 'lower < upper'),
    (lambda: MpcSettings(laguerre_terms=60, prediction_horizon=50), 'exceed'),
    (lambda: MpcSettings(sample_time=0.0), 'sample_time'),
    (lambda: Controller(depth_model(), MpcSettings(), InputLimits(-1, 1, 0.1),
                        [StateLimit('phi', -1.0, 1.0)]), 'not a state'),
    (lambda: Controller(steering_model().discretise(0.2), MpcSettings(),
                        InputLimits(-1, 1, 0.1)), 'continuous-time'),
])
def test_bad_controller_configuration_raises_value_error(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_bad_params_name_the_parameter():
    params = dict(PARAMS[node_name('depth')], **{'limits.input_min': 0.5})
    with pytest.raises(ValueError, match='limits'):
        controller_from_params('depth', params)
    params = {k: v for k, v in PARAMS[node_name('speed')].items() if k != 'model.mass'}
    with pytest.raises(ValueError, match='model.mass'):
        controller_from_params('speed', params)


def test_absurd_but_finite_measurements_never_produce_a_nan_command():
    controller = axis_controller('depth')
    controller.step([0.0, 0.0, 10.0, 0.0], 10.0)
    result = controller.step([1e300, -1e300, 1e300, -1e300], 10.0)
    assert math.isfinite(result.input)
    assert controller.limits.lower <= result.input <= controller.limits.upper
    assert result.status is StepStatus.FALLBACK


def report_infeasible(monkeypatch, failures: int) -> list:
    """Make DAQP report its first ``failures`` QPs infeasible; return the calls' kwargs."""
    real_solve = qp.daqp.solve
    calls = []

    def failing(*args, **kwargs):
        calls.append(kwargs)
        if len(calls) <= failures:
            return np.zeros(args[0].shape[0]), 0.0, -1, {'lam': np.zeros(args[3].size)}
        return real_solve(*args, **kwargs)

    monkeypatch.setattr(qp.daqp, 'solve', failing)
    return calls


def test_a_qp_reported_infeasible_is_retried_with_the_proximal_iteration(monkeypatch):
    calls = report_infeasible(monkeypatch, 1)
    result = axis_controller('depth').step([0.0, 0.0, 0.0, 0.0], 100.0)
    assert len(calls) == 2 and 'eps_prox' in calls[1]
    assert result.status is StepStatus.CONSTRAINED


def test_a_failing_state_constrained_qp_falls_back_to_the_input_limits_only(monkeypatch):
    calls = report_infeasible(monkeypatch, 2)  # the full QP and its proximal retry
    controller = axis_controller('depth')
    result = controller.step([0.0, 0.0, 0.0, 0.0], 100.0)
    assert len(calls) == 3 and 'eps_prox' in calls[1]
    assert result.status is StepStatus.FALLBACK
    assert 'input limits only' in result.message
    assert 0.0 < abs(result.input) <= controller.limits.rate
