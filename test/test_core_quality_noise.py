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

"""Issue 8, fin activity under sensor noise: the hold designs."""

import math

from auv_mpc_ros.core.autopilot import build_axis_controller, HOLD_BAND, HOLD_WEIGHT, \
    match_plant, node_name
from auv_mpc_ros.core.axis_controller import HOLD_DWELL_PERIODS
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.metrics import reversals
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
