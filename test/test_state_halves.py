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

"""StateHalves without ROS: the odometry and actuator halves of a state joined by stamp."""

from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes.state_halves import Half, Joined, StateHalves
import pytest

NS = 1_000_000_000


def odometry(k: int) -> VehicleState:
    """Return the odometry half of instant ``k``: actuator fields at zero."""
    return VehicleState(down=float(k), u=1.5, yaw=0.1 * k)


def actuators(k: int) -> VehicleState:
    """Return the actuator half of instant ``k``: the other fields at zero."""
    return VehicleState(rudder=0.01 * k, stern_plane=-0.02 * k, thrust=3.0 + k)


def whole(k: int) -> VehicleState:
    """Return the state of instant ``k``, both halves."""
    return VehicleState(down=float(k), u=1.5, yaw=0.1 * k, rudder=0.01 * k,
                        stern_plane=-0.02 * k, thrust=3.0 + k)


@pytest.mark.parametrize('first', list(Half))
def test_the_halves_of_one_stamp_make_the_state_in_either_order(first):
    halves = StateHalves()
    parts = {Half.ODOMETRY: odometry(3), Half.ACTUATORS: actuators(3)}
    second, = set(Half) - {first}
    assert halves.add(first, 3 * NS, parts[first]) is None
    assert halves.add(second, 3 * NS, parts[second]) == Joined(3 * NS, whole(3))
    # Taken out: a repeat of one half waits for a new other half.
    assert halves.add(first, 3 * NS, parts[first]) is None


def test_with_a_backlog_each_half_waits_for_its_own_stamp():
    halves = StateHalves()
    assert halves.add(Half.ODOMETRY, 1 * NS, odometry(1)) is None
    assert halves.add(Half.ODOMETRY, 2 * NS, odometry(2)) is None
    assert halves.add(Half.ACTUATORS, 2 * NS, actuators(2)) == Joined(2 * NS, whole(2))
    assert halves.add(Half.ACTUATORS, 1 * NS, actuators(1)) == Joined(1 * NS, whole(1))


def test_only_the_newest_keep_halves_wait():
    halves = StateHalves(keep=2)
    for k in (1, 2, 3):
        assert halves.add(Half.ACTUATORS, k * NS, actuators(k)) is None
    assert halves.add(Half.ODOMETRY, 1 * NS, odometry(1)) is None  # dropped: oldest of three
    assert halves.add(Half.ODOMETRY, 2 * NS, odometry(2)) == Joined(2 * NS, whole(2))


def test_in_real_time_the_newest_two_make_the_state_whatever_their_stamps():
    halves = StateHalves(by_stamp=False)
    assert halves.add(Half.ODOMETRY, 1 * NS, odometry(1)) is None
    assert halves.add(Half.ODOMETRY, 2 * NS, odometry(2)) is None
    assert halves.add(Half.ACTUATORS, 1 * NS, actuators(1)) == Joined(
        2 * NS, VehicleState(down=2.0, u=1.5, yaw=0.2, rudder=0.01, stern_plane=-0.02,
                             thrust=4.0))
    # Nothing is taken out: each newer half makes a newer state, stamped by its odometry.
    assert halves.add(Half.ACTUATORS, 2 * NS, actuators(2)) == Joined(2 * NS, whole(2))
    assert halves.add(Half.ODOMETRY, 3 * NS, odometry(3)).stamp == 3 * NS


@pytest.mark.parametrize('by_stamp', [True, False])
def test_clear_forgets_every_half(by_stamp):
    halves = StateHalves(by_stamp=by_stamp)
    halves.add(Half.ODOMETRY, 1 * NS, odometry(1))
    halves.clear()
    assert halves.add(Half.ACTUATORS, 1 * NS, actuators(1)) is None


def test_keep_below_one_is_a_value_error():
    with pytest.raises(ValueError, match='keep must be at least 1'):
        StateHalves(keep=0)
