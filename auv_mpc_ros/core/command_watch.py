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
The vehicle's own defence against its autopilot: actuator ranges and stale commands.

A real vehicle does not trust a lost autopilot: once an actuator has had a
command, more than ``command_stale_periods`` control periods of plant time
without a finite one put the whole vehicle in its failsafe
(``vehicle_failsafe.*``: thrust zero, fins to the rise position) until every
actuator is commanded again.  The plant-simulator node logs and reports it.
"""

from typing import Dict, List, Mapping, Optional, Tuple

from .autopilot import AXES
from .axis_controller import COMMAND_FIELDS
from .plants import actuator_limits
from .vehicle import Commands


def command_ranges(params: Mapping) -> Dict[str, Tuple[float, float]]:
    """Return the actuator range of each axis (N or rad): the vehicle file's actuator limits."""
    return actuator_limits(params).command_ranges()


class CommandWatch:
    """
    Which actuators' commands are stale, and the commands the actuators get.

    :param params: the plant_simulator parameters (``command_stale_periods``,
        ``control_period``, ``vehicle_failsafe.*``).
    """

    def __init__(self, params: Mapping):
        """Start with no command seen (nothing stale)."""
        #: Plant seconds without a finite command after which an actuator is stale.
        self.stale_after = params['command_stale_periods'] * params['control_period']
        #: The commands of the vehicle failsafe.
        self.failsafe = Commands(**{field: params[f'vehicle_failsafe.{field}']
                                    for field in COMMAND_FIELDS.values()})
        #: Plant time (s) of the last finite command of each axis (None: none yet).
        self.command_times: Dict[str, Optional[float]] = dict.fromkeys(AXES)
        #: Axes whose commands are stale: the vehicle failsafe is on while not empty.
        self.stale_axes: List[str] = []

    def commanded(self, axis: str, time: float) -> None:
        """Record a finite command of ``axis`` at plant ``time`` (s)."""
        self.command_times[axis] = time

    def update(self, now: float) -> bool:
        """Grade the commands at plant time ``now`` (s); return whether the stale axes changed."""
        stale = [axis for axis, t in self.command_times.items()
                 if t is not None and now - t > self.stale_after]
        changed = stale != self.stale_axes
        self.stale_axes = stale
        return changed

    def applied(self, commands: Commands) -> Commands:
        """Return what the actuators get: the held ``commands``, or the vehicle failsafe."""
        return self.failsafe if self.stale_axes else commands
