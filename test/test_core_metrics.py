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

import json
import math

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.metrics import (
    axis_metrics, AxisLimits, last_step, limits_from_params, metrics_markdown, metrics_table,
    params_limits)
from auv_mpc_ros.core.scenarios import AxisSchedule, Sine
from auv_mpc_ros.core.signal_metrics import (
    integral_absolute_error, overshoot, rise_time, settling_time, total_variation)
import numpy as np
import pytest

TAU = 2.0
TIME = np.linspace(0.0, 15.0 * TAU, 30001)
FIRST_ORDER = 1.0 - np.exp(-TIME / TAU)
WIDE = AxisLimits(-1e9, 1e9, 1e9)


def second_order(zeta, omega=1.0):
    """Return the unit step response of omega^2 / (s^2 + 2 zeta omega s + omega^2)."""
    damped = omega * math.sqrt(1.0 - zeta ** 2)
    time = np.linspace(0.0, 60.0, 60001)
    phase = math.acos(zeta)
    response = 1.0 - np.exp(-zeta * omega * time) * np.sin(damped * time + phase) / math.sqrt(
        1.0 - zeta ** 2)
    return time, response


def test_first_order_rise_settling_overshoot():
    assert rise_time(TIME, FIRST_ORDER, 0.0, 1.0) == pytest.approx(math.log(9.0) * TAU, rel=1e-4)
    assert settling_time(TIME, 1.0 - FIRST_ORDER, 0.02) == pytest.approx(
        math.log(50.0) * TAU, rel=1e-4)
    assert overshoot(FIRST_ORDER, 0.0, 1.0) == 0.0


def test_downward_step_is_symmetric():
    falling = 5.0 - 3.0 * FIRST_ORDER
    assert rise_time(TIME, falling, 5.0, 2.0) == pytest.approx(math.log(9.0) * TAU, rel=1e-4)
    assert settling_time(TIME, 2.0 - falling, 0.02 * 3.0) == pytest.approx(
        math.log(50.0) * TAU, rel=1e-4)
    assert overshoot(falling, 5.0, 2.0) == 0.0


@pytest.mark.parametrize('zeta', [0.2, 0.5, 0.7])
def test_second_order_overshoot(zeta):
    time, response = second_order(zeta)
    expected = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta ** 2))
    assert overshoot(response, 0.0, 1.0) == pytest.approx(expected, rel=1e-5)
    # The 2 % band is last left on a peak of the envelope-bounded oscillation.
    settle = settling_time(time, 1.0 - response, 0.02)
    envelope_bound = -math.log(0.02 * math.sqrt(1.0 - zeta ** 2)) / zeta
    assert settle <= envelope_bound + 1e-9
    assert abs(1.0 - response[time >= settle]).max() <= 0.02 + 1e-12


def test_unreached_and_unsettled_give_none():
    half = 0.5 * FIRST_ORDER
    assert rise_time(TIME, half, 0.0, 1.0) is None
    assert settling_time(TIME, 1.0 - half, 0.02) is None
    assert rise_time(TIME, FIRST_ORDER, 1.0, 1.0) is None
    assert settling_time(TIME, np.zeros_like(TIME), 0.02) == 0.0


def test_iae_and_total_variation_of_known_signals():
    assert integral_absolute_error(TIME, 1.0 - FIRST_ORDER) == pytest.approx(
        TAU * (1.0 - math.exp(-15.0)), rel=1e-6)
    time = np.linspace(0.0, 2.0 * math.pi, 100001)
    assert integral_absolute_error(time, np.sin(time)) == pytest.approx(4.0, rel=1e-6)
    assert total_variation([0.0, 1.0, -1.0, -1.0, 0.5]) == pytest.approx(4.5)


def test_axis_metrics_of_a_first_order_step():
    setpoint = np.ones_like(TIME)
    command = np.exp(-TIME / TAU)
    metrics = axis_metrics('speed', TIME, FIRST_ORDER, setpoint, command, WIDE,
                           step=(0.0, 1.0))
    assert metrics.rise_time == pytest.approx(math.log(9.0) * TAU, rel=1e-4)
    assert metrics.settling_time == pytest.approx(math.log(50.0) * TAU, rel=1e-4)
    assert metrics.overshoot == 0.0 and metrics.overshoot_percent == 0.0
    assert metrics.steady_state_error == pytest.approx(0.0, abs=1e-5)
    assert metrics.iae == pytest.approx(TAU, rel=1e-5)
    assert metrics.max_abs_error == pytest.approx(1.0)
    assert metrics.control_effort == pytest.approx(1.0, rel=1e-5)
    assert metrics.peak_input == pytest.approx(1.0)
    assert (metrics.input_violations, metrics.rate_violations, metrics.state_violations) == (
        0, 0, 0)
    json.dumps(metrics.to_dict())


def test_step_metrics_start_at_the_step_time():
    shifted = np.where(TIME >= 5.0, 1.0 - np.exp(-(TIME - 5.0) / TAU), 0.0)
    setpoint = np.where(TIME >= 5.0, 1.0, 0.0)
    metrics = axis_metrics('depth', TIME, shifted, setpoint, np.zeros_like(TIME), WIDE,
                           step=(5.0, 1.0))
    assert metrics.step_time == 5.0
    assert metrics.settling_time == pytest.approx(math.log(50.0) * TAU, rel=1e-3)


def test_violations_are_counted_per_sample():
    time = np.arange(6) * 0.2
    command = np.array([0.0, 0.1, 0.3, 0.25, -0.3, -0.3])
    pitch = np.array([0.0, 0.1, 0.35, 0.36, -0.4, 0.0])
    limits = AxisLimits(-0.237, 0.237, 0.1, state_field='pitch', state_max=0.349)
    metrics = axis_metrics('depth', time, np.zeros(6), np.zeros(6), command, limits,
                           limited_state=pitch)
    assert metrics.input_violations == 4
    assert metrics.rate_violations == 2
    assert metrics.state_violations == 3
    assert metrics.state_peak == pytest.approx(0.4)
    assert metrics.rise_time is None and metrics.step_time is None


def test_heading_errors_are_wrapped():
    time = np.arange(3) * 0.2
    setpoint = np.full(3, 3.1)
    output = np.array([-3.1, -3.1, 3.1])
    metrics = axis_metrics('steering', time, output, setpoint, np.zeros(3), WIDE,
                           angular=True)
    assert metrics.max_abs_error == pytest.approx(2.0 * math.pi - 6.2)
    unwrapped = axis_metrics('steering', time, output, setpoint, np.zeros(3), WIDE)
    assert unwrapped.max_abs_error == pytest.approx(6.2)


def test_last_step_of_schedules():
    assert last_step(AxisSchedule.constant(100.0), 0.0, 40.0) == (0.0, 100.0)
    assert last_step(AxisSchedule.constant(5.0), 5.0, 40.0) is None
    steps = AxisSchedule((0.0, 10.0, 50.0), (0.0, 1.0, 3.0))
    assert last_step(steps, 0.0, 40.0) == (10.0, 1.0)
    assert last_step(steps, 0.0, 60.0) == (50.0, 2.0)
    assert last_step(AxisSchedule((0.0,), (0.0,), Sine(0.5, 20.0)), 0.0, 40.0) is None
    turn = last_step(AxisSchedule.constant(-3.0), 3.0, 40.0, angular=True)
    assert turn[1] == pytest.approx(2.0 * math.pi - 6.0)


def test_limits_from_the_params_file():
    limits = params_limits(load_params())
    assert limits['depth'].state_field == 'pitch'
    assert limits['depth'].state_max == pytest.approx(math.radians(20.0), abs=1e-3)
    assert limits['steering'].input_max == pytest.approx(0.237)
    assert limits['speed'].state_field is None
    with pytest.raises(ValueError, match='no parameters for node'):
        limits_from_params({}, 'depth_controller')
    with pytest.raises(ValueError, match='limits.input_rate_max'):
        limits_from_params({'x': {'limits.input_min': 0.0, 'limits.input_max': 1.0}}, 'x')


def test_tables_list_every_axis():
    metrics = {axis: axis_metrics(axis, TIME, FIRST_ORDER, np.ones_like(TIME),
                                  np.zeros_like(TIME), WIDE, step=(0.0, 1.0))
               for axis in ('speed', 'steering', 'depth')}
    text = metrics_table(metrics)
    markdown = metrics_markdown(metrics)
    for axis in metrics:
        assert axis in text and f'| {axis} |' in markdown
    assert '| max \\|e\\| |' in markdown
    assert len(text.splitlines()) == 5
    assert f'{math.log(50.0) * TAU:.4g}' in text
