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

"""The vehicle's failsafe on stale commands, without ROS."""

from auv_mpc_ros.core.command_watch import command_ranges, CommandWatch
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.vehicle import Commands

PARAMS = load_params()['plant_simulator']
HELD = Commands(thrust=9.0, rudder=0.02, stern_plane=0.06)


def test_only_an_actuator_once_commanded_goes_stale_and_every_one_ends_the_failsafe():
    watch = CommandWatch(PARAMS)
    after = PARAMS['command_stale_periods'] * PARAMS['control_period']
    assert watch.stale_after == after
    assert not watch.update(1000.0) and watch.applied(HELD) is HELD  # never commanded
    for axis in ('speed', 'steering', 'depth'):
        watch.commanded(axis, 0.0)
    assert not watch.update(after)  # at the limit: not yet stale
    watch.commanded('speed', 2.0 * after)
    watch.commanded('steering', 2.0 * after)
    assert watch.update(2.0 * after) and watch.stale_axes == ['depth']
    assert watch.applied(HELD) == watch.failsafe
    assert watch.failsafe == Commands(**{field: PARAMS[f'vehicle_failsafe.{field}']
                                         for field in ('thrust', 'rudder', 'stern_plane')})
    assert not watch.update(2.0 * after)  # no change, still in the failsafe
    watch.commanded('depth', 2.5 * after)
    assert watch.update(2.5 * after) and watch.stale_axes == []
    assert watch.applied(HELD) is HELD


def test_the_command_ranges_are_the_vehicle_file_actuator_limits():
    ranges = command_ranges(PARAMS)
    assert ranges['steering'] == ranges['depth'] and ranges['depth'][0] == -ranges['depth'][1]
    for axis, field in (('speed', 'thrust'), ('steering', 'rudder'), ('depth', 'stern_plane')):
        low, high = ranges[axis]
        assert low < high and low <= PARAMS[f'vehicle_failsafe.{field}'] <= high
