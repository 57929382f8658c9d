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

"""Autopilot wiring: vehicle-state fields, commands, params validation."""

import math

from auv_mpc_ros.core.autopilot import (
    Autopilot, AXES, build_axis_controller, COMMAND_FIELDS, match_plant, node_name)
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.models import depth_model
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import build_closed_loop, simulate
from auv_mpc_ros.core.vehicle import Commands, Setpoints, VehicleState
from auv_mpc_ros.core.vehicle_file import load_vehicle
import numpy as np
import pytest

PARAMS = load_params()


def test_autopilot_commands_each_actuator_from_its_own_axis():
    autopilot = Autopilot.from_params(PARAMS)
    assert autopilot.control_period == 0.2
    state = VehicleState(u=1.54, thrust=4.3, yaw=0.0, down=5.0)
    commands, results = autopilot.step(state, Setpoints(speed=1.54, heading=0.3, depth=5.0))
    assert isinstance(commands, Commands)
    assert set(results) == set(AXES)
    for axis in AXES:
        assert getattr(commands, COMMAND_FIELDS[axis]) == results[axis].input
    # Heading set point to starboard (clockwise) needs negative rudder (positive yaws to port).
    assert commands.rudder < 0.0
    # Speed and depth already at their set points: bumpless, thrust stays at trim.
    assert math.isclose(commands.thrust, 4.3, abs_tol=1e-9)
    assert results['depth'].status is not StepStatus.FALLBACK


def test_axis_controllers_read_the_marine_state_fields():
    paper = match_plant(PARAMS, 'linear')
    depth = build_axis_controller('depth', paper[node_name('depth')])
    state = VehicleState(w=0.1, q=0.2, down=3.0, pitch=-0.1, stern_plane=0.05)
    assert depth.model_state(state).tolist() == [0.1, 0.2, 3.0, -0.1]
    steering = build_axis_controller('steering', paper[node_name('steering')])
    assert steering.model_state(VehicleState(v=1.0, r=2.0, yaw=3.0)).tolist() == [1.0, 2.0, 3.0]
    # With the fin lag in the model, the actual fin angle is a state too.
    lagged = build_axis_controller('depth', PARAMS[node_name('depth')])
    assert lagged.model_state(state).tolist() == [0.1, 0.2, 3.0, -0.1, 0.05]


def test_match_plant_flies_each_plant_with_its_own_model():
    linear = match_plant(PARAMS, 'linear')
    remus = match_plant(PARAMS, 'remus100')
    for axis in ('steering', 'depth'):
        assert linear[node_name(axis)]['model.source'] == 'paper'
        assert linear[node_name(axis)]['model.actuator_time_constant'] == 0.0
        assert remus[node_name(axis)]['model.source'] == 'remus100'
        assert remus[node_name(axis)]['model.actuator_time_constant'] == load_vehicle(
            PARAMS['plant_simulator']['vehicle']).limits.fin_time_constant
    np.testing.assert_array_equal(
        build_axis_controller('depth', linear['depth_controller']).controller.model.B,
        depth_model().B)
    remus_depth = build_axis_controller('depth', remus['depth_controller']).controller.model
    assert remus_depth.state_names == ('w', 'q', 'z', 'theta', 'stern_plane')
    assert abs(remus_depth.A[1, 4]) < abs(depth_model().B[1, 0])  # weaker stern plane
    with pytest.raises(ValueError, match='unknown plant'):
        match_plant(PARAMS, 'submarine')
    with pytest.raises(ValueError, match='model.source'):
        build_axis_controller('depth', dict(PARAMS['depth_controller'],
                                            **{'model.source': 'fossen'}))


def test_match_plant_keeps_an_identified_speed_model_and_sets_the_vehicle_one_otherwise():
    identified = {'model.source': 'identified', 'model.mass': 40.0, 'model.damping': 7.0}
    params = dict(PARAMS, speed_controller=dict(PARAMS['speed_controller'], **identified))
    kept = match_plant(params, 'remus100')['speed_controller']
    assert {name: kept[name] for name in identified} == identified
    vehicle = match_plant(PARAMS, 'remus100')['speed_controller']
    assert vehicle['model.mass'] != 40.0 and vehicle['model.drag_coefficient'] > 0.0
    with pytest.raises(ValueError, match='model.source'):
        build_axis_controller('speed', dict(PARAMS['speed_controller'],
                                            **{'model.source': 'fossen'}))


def test_setpoint_ranges_come_from_the_params_file():
    depth = build_axis_controller('depth', PARAMS['depth_controller'])
    assert depth.setpoint_range == (0.0, 100.0)
    assert build_axis_controller('speed', PARAMS['speed_controller']).setpoint_range == (0.0, 2.5)
    heading = build_axis_controller('steering', PARAMS['steering_controller'])
    assert heading.setpoint_range == (-math.inf, math.inf)
    with pytest.raises(ValueError, match='setpoint.min < setpoint.max'):
        build_axis_controller('depth', dict(PARAMS['depth_controller'], **{'setpoint.max': -1.0}))


def test_unknown_axis_and_incomplete_autopilot_are_refused():
    with pytest.raises(ValueError, match='unknown axis'):
        build_axis_controller('roll', PARAMS['depth_controller'])
    controllers = {'depth': build_axis_controller('depth', PARAMS['depth_controller'])}
    with pytest.raises(ValueError, match='one controller per axis'):
        Autopilot(controllers)


def test_the_depth_model_reads_the_rate_of_the_pitch_angle():
    depth = build_axis_controller('depth', load_params()['depth_controller'])
    roll = 0.05
    state = VehicleState(q=0.01, r=0.2, roll=roll, pitch=0.1, down=3.0, w=0.1)
    q = depth.model_state(state)[depth.controller.model.state_index('q')]
    assert q == pytest.approx(0.01 * math.cos(roll) - 0.2 * math.sin(roll))


def test_the_axes_share_one_current_observer_and_fly_as_each_with_its_own():
    # A ROS controller node runs its own observer on the same states: the trajectory
    # the shared one flies must be, bit for bit, the one of three observers.
    params = load_params()
    params['plant_simulator'].update({'current.speed': 0.3, 'current.direction': math.pi / 2,
                                      'noise.linear_velocity_std': 0.01})
    matched = []
    plant, autopilot, plant_name = build_closed_loop(
        params, build_autopilot=lambda p: matched.append(p) or Autopilot.from_params(p))
    shared = autopilot.current_observer
    assert shared is not None
    assert all(c.current_observer is shared for c in autopilot.controllers.values())
    trajectory = simulate(plant, autopilot, load_scenario('survey', plant_name), duration=100.0)
    assert shared.east == pytest.approx(0.3, abs=0.02)  # it learnt the cross current
    own = {axis: build_axis_controller(axis, matched[0][node_name(axis)]) for axis in AXES}
    assert len({id(c.current_observer) for c in own.values()}) == len(AXES)
    for controller in own.values():
        controller.reset()
    for measured, setpoints, commands in zip(trajectory.measured, trajectory.setpoints.tolist(),
                                             trajectory.commands.tolist()):
        state = VehicleState.from_array(measured)
        assert [own[axis].step(state, setpoint).input
                for axis, setpoint in zip(AXES, setpoints)] == commands


def test_unlike_current_observers_are_not_shared():
    params = load_params()
    params[node_name('depth')]['estimator.current_std'] = 0.006
    autopilot = Autopilot.from_params(params)
    assert autopilot.current_observer is None
    observers = {id(c.current_observer) for c in autopilot.controllers.values()}
    assert len(observers) == len(AXES)


@pytest.mark.parametrize('dropped, named', [
    (('mpc.laguerre_pole', 'limits.input_max'), 'mpc.laguerre_pole, limits.input_max'),
    (('estimator.process_std',), 'estimator.process_std'),
    (('classical.damping',), 'classical.damping'),
])
def test_a_missing_parameter_is_named_with_every_other_one_missing(dropped, named):
    params = dict(PARAMS[node_name('depth')], **{'estimator.enabled': True})
    if dropped[0].startswith('classical.'):
        params['controller.kind'] = 'classical'
    for name in dropped:
        del params[name]
    with pytest.raises(ValueError, match=f'^missing parameter\\(s\\): {named}$'):
        build_axis_controller('depth', params)
