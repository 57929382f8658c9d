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

import copy
import math

from auv_mpc_ros.core.autopilot import AXES
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.core.linear_plant import LinearPlant
from auv_mpc_ros.core.metrics import exercised_axes, params_limits, trajectory_metrics
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import (
    build_closed_loop, control_steps, run_scenario, simulate, start_state)
from auv_mpc_ros.core.vehicle import Commands, STATE_FIELDS, VehicleState
import numpy as np
import pytest

PARAMS = load_params()
LIMITS = params_limits(PARAMS)
PITCH_MAX = PARAMS['depth_controller']['limits.pitch_max']
#: 100 m at 1.54 m/s with |pitch| <= 20 deg, two pitch transitions included (vehicle_facts.md).
DEPTH_BOUND = 191.1


class RecordingPlant:
    """A plant that logs every call and moves its depth by the thrust it is given."""

    def __init__(self, calls):
        self.dt = 0.05
        self.calls = calls
        self._x = np.zeros(len(STATE_FIELDS))
        self._time = 0.0

    @property
    def time(self):
        return self._time

    @property
    def state(self):
        return VehicleState.from_array(self._x)

    def reset(self, initial):
        self.calls.append(('reset', initial))
        self._x = initial.to_array()
        self._time = 0.0

    def measure(self):
        self.calls.append(('measure', self._time))
        return self.state

    def step(self, commands, duration):
        self.calls.append(('plant.step', self._time, commands, duration))
        self._x[STATE_FIELDS.index('down')] += commands.thrust
        self._time += duration
        return self.state


class RecordingAutopilot:
    """An autopilot that logs every call and commands thrust = k (the call number)."""

    control_period = 0.2

    def __init__(self, calls):
        self.calls = calls
        self.k = 0

    def reset(self):
        self.calls.append(('autopilot.reset',))

    def step(self, state, setpoints):
        self.calls.append(('autopilot.step', state.down, setpoints))
        results = {axis: StepResult(float(self.k), StepStatus.CONSTRAINED, 2, 1e-5, 0.5)
                   for axis in AXES}
        commands = Commands(thrust=float(self.k), rudder=0.1, stern_plane=-0.1)
        self.k += 1
        return commands, results


def test_loop_calls_measure_autopilot_plant_in_lockstep():
    calls = []
    scenario = load_scenario('survey', 'linear')
    trajectory = simulate(RecordingPlant(calls), RecordingAutopilot(calls), scenario,
                          duration=1.0)
    assert calls[0][0] == 'reset' and calls[1] == ('autopilot.reset',)
    assert calls[0][1] == VehicleState(u=1.54)
    loop = calls[2:]
    assert [call[0] for call in loop] == ['measure', 'autopilot.step', 'plant.step'] * 5
    for k in range(5):
        measure, step, plant_step = loop[3 * k: 3 * k + 3]
        assert measure[1] == pytest.approx(0.2 * k)
        assert step[1] == sum(range(k))
        assert step[2] == scenario.schedule.at(0.2 * k)
        assert plant_step[2].thrust == k and plant_step[3] == 0.2
    assert trajectory.time.tolist() == [0.2 * k for k in range(5)]
    assert trajectory.field('down').tolist() == [0.0, 0.0, 1.0, 3.0, 6.0]
    assert trajectory.final_state[STATE_FIELDS.index('down')] == 10.0
    assert trajectory.command('speed').tolist() == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert np.all(trajectory.status == StepStatus.CONSTRAINED.value)
    assert np.all(trajectory.active_constraints == 2) and np.all(trajectory.slack == 0.5)
    assert trajectory.plant_dt == 0.05 and trajectory.duration == pytest.approx(1.0)


def test_logged_commands_replayed_open_loop_reproduce_the_states():
    trajectory = run_scenario('survey', 'linear', duration=150.0)
    plant = LinearPlant()
    plant.reset(VehicleState.from_array(trajectory.state[0]))
    for k in range(trajectory.n_steps):
        assert np.array_equal(plant.state.to_array(), trajectory.state[k])
        plant.step(Commands(*trajectory.commands[k]), trajectory.control_period)
    assert np.array_equal(plant.state.to_array(), trajectory.final_state)


def noisy_params(seed):
    params = copy.deepcopy(PARAMS)
    params['plant_simulator'].update({'seed': seed, 'noise.position_std': 0.05,
                                      'noise.angle_std': 0.002})
    return params


@pytest.mark.parametrize('plant_name', ['linear', 'remus100'])
def test_same_seed_gives_bitwise_identical_trajectories(plant_name):
    runs = [run_scenario('survey', plant_name, noisy_params(seed), duration=30.0)
            for seed in (7, 7, 8)]
    assert runs[0].same_as(runs[1])
    assert not np.array_equal(runs[0].measured, runs[2].measured)
    assert not np.array_equal(runs[0].measured, runs[0].state)


def test_start_state_is_trimmed():
    plant, _, _ = build_closed_loop(PARAMS, 'linear')
    state = start_state(plant, load_scenario('paper-heading-step', 'linear'))
    assert (state.u, state.down, state.yaw) == (1.54, 0.0, 0.0)
    assert state.thrust == pytest.approx(plant.trim_thrust(1.54))


def test_durations_must_be_whole_control_periods():
    assert control_steps(300.0, 0.2) == 1500
    for bad in (0.1, 1.1, -1.0, math.nan):
        with pytest.raises(ValueError, match='duration'):
            control_steps(bad, 0.2)


def test_trajectory_accessors():
    trajectory = run_scenario('paper-heading-step', 'linear', duration=2.0)
    assert np.array_equal(trajectory.output('steering'), trajectory.field('yaw'))
    assert np.array_equal(trajectory.output('depth'), trajectory.field('down'))
    assert np.all(trajectory.setpoint('steering') == 1.0)
    with pytest.raises(ValueError, match='unknown state field'):
        trajectory.field('altitude')
    with pytest.raises(ValueError, match='unknown axis'):
        trajectory.command('roll')


def metrics_of(name, plant_name, duration=None):
    trajectory = run_scenario(name, plant_name, duration=duration)
    return trajectory, trajectory_metrics(trajectory, LIMITS)


def assert_within_limits(metrics):
    for axis_metrics in metrics.values():
        assert axis_metrics.input_violations == 0, axis_metrics
        assert axis_metrics.rate_violations == 0, axis_metrics


def assert_step(metrics, axis, rise, settling, overshoot_percent, steady_state_error):
    """Bound the step response of ``axis`` (times in s, overshoot in %) and the limits."""
    step = metrics[axis]
    assert step.rise_time <= rise and step.settling_time <= settling
    assert step.overshoot_percent <= overshoot_percent
    assert abs(step.steady_state_error) <= steady_state_error
    assert_within_limits(metrics)


# The paper's four scenarios on the paper's own (linear) plant.


def test_linear_depth_step_settles_at_the_pitch_bound():
    trajectory, metrics = metrics_of('paper-depth', 'linear')
    depth = metrics['depth']
    assert depth.settling_time <= 1.02 * DEPTH_BOUND
    assert depth.overshoot <= 0.1
    assert abs(depth.steady_state_error) <= 0.01
    assert depth.state_violations == 0 and depth.state_peak <= PITCH_MAX + 1e-6
    assert_within_limits(metrics)
    # The axes not exercised stay put on the decoupled plant.
    assert metrics['steering'].max_abs_error == 0.0
    assert metrics['speed'].max_abs_error <= 1e-9


def test_linear_heading_step():
    _, metrics = metrics_of('paper-heading-step', 'linear')
    assert_step(metrics, 'steering', 4.0, 8.0, 5.0, 1e-3)


def test_linear_heading_sine_is_tracked_with_a_small_lag():
    trajectory, metrics = metrics_of('paper-heading-sine', 'linear')
    error = wrap_angle(trajectory.setpoint('steering') - trajectory.output('steering'))
    assert np.max(np.abs(error)) <= 0.2
    last_period = trajectory.time >= trajectory.duration - 20.0
    swing = np.ptp(trajectory.output('steering')[last_period])
    assert swing == pytest.approx(1.0, abs=0.05)
    assert metrics['steering'].settling_time is None
    assert_within_limits(metrics)


def test_linear_speed_step_from_rest():
    _, metrics = metrics_of('paper-speed', 'linear')
    assert_step(metrics, 'speed', 5.0, 8.0, 2.0, 1e-3)


def test_linear_survey_settles_every_leg():
    trajectory, metrics = metrics_of('survey', 'linear')
    assert exercised_axes(trajectory.scenario) == AXES
    assert metrics['depth'].settling_time <= 70.0
    assert metrics['steering'].step_time == 120.0 and metrics['steering'].settling_time <= 8.0
    assert metrics['speed'].step_time == 180.0 and metrics['speed'].settling_time <= 8.0
    assert_within_limits(metrics)


# The same scenarios on the nonlinear 6-DOF plant.  The MPCs' models are the paper's, not this
# plant's, so the bounds are looser than on the linear plant; bench/bench_closed_loop.py checks
# the performance targets and reports where they are missed.


def assert_held(metrics, axis, tolerance):
    assert metrics[axis].max_abs_error <= tolerance, metrics[axis]


def test_remus100_depth_step():
    trajectory, metrics = metrics_of('paper-depth', 'remus100')
    depth = metrics['depth']
    # The targets: 2 % settling within 1.10 x the 20-degree physical bound,
    # overshoot <= 0.5 m; pitch may pass the soft 20-degree limit by model mismatch only.
    assert depth.settling_time is not None and depth.settling_time <= 1.10 * DEPTH_BOUND
    assert depth.overshoot <= 0.5 and abs(depth.steady_state_error) <= 0.05
    assert depth.state_peak <= math.radians(21.5)
    assert np.max(np.abs(trajectory.field('stern_plane'))) <= 0.237 + 1e-9
    assert_within_limits(metrics)
    assert_held(metrics, 'speed', 0.1)
    assert np.max(np.abs(trajectory.field('yaw'))) <= 1e-6


def test_remus100_heading_step():
    _, metrics = metrics_of('paper-heading-step', 'remus100')
    assert_step(metrics, 'steering', 4.0, 10.0, 20.0, 0.01)
    assert_held(metrics, 'depth', 0.1)
    assert_held(metrics, 'speed', 0.15)


def test_remus100_heading_sine():
    trajectory, metrics = metrics_of('paper-heading-sine', 'remus100')
    assert metrics['steering'].max_abs_error <= 0.15
    last_period = trajectory.time >= trajectory.duration - 40.0
    assert np.ptp(trajectory.output('steering')[last_period]) == pytest.approx(1.0, abs=0.1)
    assert_within_limits(metrics)
    assert_held(metrics, 'depth', 0.1)


def test_remus100_speed_step():
    _, metrics = metrics_of('paper-speed', 'remus100')
    assert_step(metrics, 'speed', 8.0, 12.0, 5.0, 0.01)
    assert_held(metrics, 'depth', 0.1)


def test_remus100_survey():
    trajectory, metrics = metrics_of('survey', 'remus100')
    depth = trajectory.output('depth')
    assert np.max(np.abs(depth[trajectory.time >= 90.0] - 30.0)) <= 0.3
    heading_error = wrap_angle(trajectory.setpoint('steering') - trajectory.output('steering'))
    assert np.max(np.abs(heading_error[trajectory.time >= 135.0])) <= 0.1
    speed = metrics['speed']
    assert speed.step_time == 180.0 and abs(speed.steady_state_error) <= 0.02
    assert_within_limits(metrics)
