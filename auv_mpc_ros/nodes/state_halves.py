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

"""
The two halves of a vehicle state, ``odom`` and ``actuators``, joined into one state.

The plant publishes both halves of an instant with one stamp on two topics
(see :mod:`auv_mpc_ros.nodes.conversions`): they may come in either order
and, with a backlog, after halves of later stamps.  Pure (no ROS): the
mission log, the identification experiment and the controllers' state input
join their halves here.
"""

from dataclasses import replace
import enum
from typing import Dict, NamedTuple, Optional

from auv_mpc_ros.core.vehicle import VehicleState


class Half(enum.Enum):
    """Which half of a state a message carries."""

    ODOMETRY = 'the state with its actuator fields at zero'
    ACTUATORS = 'the actuator fields (rudder, stern_plane, thrust) only'


class Joined(NamedTuple):
    """A whole state and the stamp (ns) of its odometry."""

    stamp: int
    state: VehicleState


class StateHalves:
    """
    Join the odometry and actuator halves of a state: by equal stamps, or the newest two.

    :param by_stamp: join only the halves of one stamp (each half waits, among the
        newest ``keep`` of its kind, for the other; a joined pair is taken out).
        False: the newest half of each kind make the state, whatever their stamps
        (real time, where the newest state matters more than a matched one).
    :param keep: halves of one kind kept waiting for their other half (>= 1).
    """

    def __init__(self, by_stamp: bool = True, keep: int = 20):
        """Start with no half; ValueError if ``keep`` < 1."""
        if keep < 1:
            raise ValueError(f'keep must be at least 1, got {keep}')
        self.by_stamp, self.keep = by_stamp, keep
        self._waiting: Dict[Half, Dict[int, VehicleState]] = {half: {} for half in Half}

    def add(self, half: Half, stamp: int, state: VehicleState) -> Optional[Joined]:
        """
        Take one half of a state; return the state it completes (None: none yet).

        :param stamp: the message's stamp (ns).
        :param state: the half, as :class:`Half` says (the other fields are not read).
        """
        waiting = self._waiting[half]
        if not self.by_stamp:
            waiting.clear()  # the newest only
        waiting[stamp] = state
        odometry, actuators = self._waiting[Half.ODOMETRY], self._waiting[Half.ACTUATORS]
        if not self.by_stamp:
            if not odometry or not actuators:
                return None
            (odometry_stamp, odometry_half), = odometry.items()
            (actuator_half,) = actuators.values()
            return Joined(odometry_stamp, _joined(odometry_half, actuator_half))
        if stamp not in odometry or stamp not in actuators:
            for old in sorted(waiting)[:-self.keep]:
                del waiting[old]
            return None
        return Joined(stamp, _joined(odometry.pop(stamp), actuators.pop(stamp)))

    def clear(self) -> None:
        """Forget every half (a restarted plant, or a state logged once per period)."""
        for waiting in self._waiting.values():
            waiting.clear()


def _joined(odometry: VehicleState, actuators: VehicleState) -> VehicleState:
    return replace(odometry, rudder=actuators.rudder, stern_plane=actuators.stern_plane,
                   thrust=actuators.thrust)
