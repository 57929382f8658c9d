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

"""Issue 8, fin activity under sensor noise: the hold designs and the command filter."""

import math

from auv_mpc_ros.core.autopilot import build_axis_controller, HOLD_BAND, HOLD_FILTER, \
    HOLD_WEIGHT, match_plant, node_name
from auv_mpc_ros.core.axis_controller import CommandFilter, HOLD_DWELL_PERIODS
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.signal_metrics import reversals, total_variation
from auv_mpc_ros.core.simulation import run_scenario
from auv_mpc_ros.core.vehicle import VehicleState
import numpy as np
import pytest

#: The campaigns' sensor noise (config/campaigns/survey_robustness.yaml).
NOISE = {'noise.position_std': 0.02, 'noise.angle_std': 0.002,
         'noise.linear_velocity_std': 0.01, 'noise.angular_velocity_std': 0.002}
FIN_DEAD_BAND = 0.01 * 2 * 0.237


def test_sensor_noise_moves_the_fins_less_while_holding():
    # Before (one design throughout): 133 stern-plane and 103 rudder reversals in the
    # 40 s after the turn, holding 5 m.
    params = load_params()
    params['plant_simulator'].update(NOISE)
    trajectory = run_scenario('paper-heading-step', params=params)
    late = trajectory.time >= 20.0
    assert reversals(trajectory.command('depth')[late], FIN_DEAD_BAND) <= 80
    assert reversals(trajectory.command('steering')[late], FIN_DEAD_BAND) <= 85
    assert np.abs(trajectory.field('down')[late] - 5.0).max() < 0.1


def _depth_axis():
    params = match_plant(load_params(), 'remus100')[node_name('depth')]
    return build_axis_controller('depth', params), params


def test_the_hold_design_takes_over_once_the_depth_has_settled():
    axis, params = _depth_axis()
    level = VehicleState(down=5.0, u=1.54)
    for _ in range(HOLD_DWELL_PERIODS):
        axis.step(level, 5.0)
    assert not axis.holding  # not yet: the arrival's transient may still be on
    axis.step(level, 5.0)
    assert axis.holding
    assert axis.controller.settings.input_rate_weight == params[HOLD_WEIGHT]
    axis.step(level, 5.0 + 2.5 * params[HOLD_BAND])  # a new set point: acquire it
    assert not axis.holding
    assert axis.controller.settings.input_rate_weight == params['mpc.input_rate_weight']
    axis.reset()
    assert not axis.holding


def test_the_hold_design_flies_a_steady_descent_with_the_error_clipped():
    axis, params = _depth_axis()
    far = 2.0 * params['mpc.error_max']  # the governor clips the error: a steady descent
    for _ in range(HOLD_DWELL_PERIODS + 1):
        axis.step(VehicleState(down=5.0, u=1.54), 5.0 + far)
    assert axis.holding
    # Within the clip the level-off begins: back to the acquiring design.
    axis.step(VehicleState(down=5.0 + far - 1.0, u=1.54), 5.0 + far)
    assert not axis.holding


def test_the_hold_design_is_checked():
    _, params = _depth_axis()
    with pytest.raises(ValueError, match='must be positive'):
        build_axis_controller('depth', dict(params, **{HOLD_BAND: -1.0}))
    single = build_axis_controller('depth', dict(params, **{HOLD_WEIGHT: 0.0}))
    for _ in range(2 * HOLD_DWELL_PERIODS):
        single.step(VehicleState(down=5.0, u=1.54), 5.0)
    assert not single.holding


def test_the_paper_plant_is_flown_with_one_design():
    paper = match_plant(load_params(), 'linear')
    assert all(paper[node_name(axis)].get(HOLD_WEIGHT, 0.0) == 0.0
               for axis in ('speed', 'steering', 'depth'))
    assert math.isfinite(paper[node_name('depth')]['mpc.input_rate_weight'])


def test_the_filtered_heading_hold_rolls_the_gyro_noise_off_the_rudder():
    # Before (the hold design without its command filter): 67 rudder reversals and
    # 0.90 rad of travel in the 40 s after the turn.
    params = load_params()
    params['plant_simulator'].update(NOISE)
    trajectory = run_scenario('paper-heading-step', params=params)
    late = trajectory.time >= 20.0
    rudder = trajectory.command('steering')[late]
    assert reversals(rudder, FIN_DEAD_BAND) <= 30
    assert total_variation(rudder) < 0.5
    error = trajectory.output('steering') - trajectory.setpoint('steering')
    assert np.abs(error[late]).max() < math.radians(1.0)


def test_the_command_filter_is_the_sampled_first_order_lag():
    lag, period = 1.0, 0.2
    command_filter = CommandFilter(lag, period)
    command_filter.start(0.0)
    published = command_filter.step(1.0)
    decay = math.exp(-period / lag)
    # The mean of 1 - exp(-t / T) over the period, and its value at the period's end.
    assert published == pytest.approx(1.0 - lag / period * (1.0 - decay), rel=1e-12)
    assert command_filter.state == pytest.approx(1.0 - decay, rel=1e-12)
    with pytest.raises(ValueError, match='positive time constant'):
        CommandFilter(0.0, period)


def _steering_axis():
    params = match_plant(load_params(), 'remus100')[node_name('steering')]
    return build_axis_controller('steering', params), params


def test_the_filtered_design_holds_within_the_band_and_hands_over_bumplessly():
    axis, params = _steering_axis()
    assert params[HOLD_FILTER] > 0.0
    straight = VehicleState(u=1.54, yaw=0.0, rudder=0.0)
    commands = [axis.step(straight, 0.0).input for _ in range(HOLD_DWELL_PERIODS + 1)]
    assert axis.holding
    assert axis.controller.model.state_names == ('v', 'r', 'psi', 'rudder')
    filtered = axis.controller
    assert filtered.settings.input_rate_weight == params[HOLD_WEIGHT]
    assert commands[-1] == pytest.approx(commands[-2], abs=1e-9)  # entered at rest
    # A new heading: the acquiring design continues from the command last published.
    published = axis.step(straight, 0.0).input
    axis.step(straight, 3.0 * params[HOLD_BAND])
    assert not axis.holding and axis.controller is not filtered
    assert axis.controller.settings.input_rate_weight == params['mpc.input_rate_weight']
    assert abs(axis.controller.previous_input - published) <= params['limits.input_rate_max']


def test_the_filtered_design_is_checked():
    _, params = _steering_axis()
    with pytest.raises(ValueError, match=HOLD_FILTER):
        build_axis_controller('steering', dict(params, **{HOLD_FILTER: -1.0}))
    with pytest.raises(ValueError, match='actuator_time_constant'):
        build_axis_controller('steering', dict(params, **{'model.actuator_time_constant': 0.0}))
