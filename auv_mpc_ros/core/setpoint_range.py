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
The set points a run may ask for: each controller's ``setpoint.min`` .. ``setpoint.max``.

The controller nodes refuse a set point outside them at run time; the
launcher, ``auv_mpc_sim`` and ``auv_mpc_setpoint`` check theirs up front with
the same bounds, so a bad value is an error before anything runs.
"""

import math
from typing import Dict, Iterable, Mapping, Tuple

from .autopilot import AXES, node_name, SETPOINT_FIELDS


def setpoint_ranges(params: Mapping[str, Mapping]) -> Dict[str, Tuple[float, float]]:
    """
    Return the accepted (lowest, highest) value per set-point name (speed, heading, depth).

    :param params: :func:`~auv_mpc_ros.core.config.load_params` output; an axis without
        ``setpoint.min``/``setpoint.max`` (steering) accepts any finite value.
    """
    ranges = {}
    for axis in AXES:
        values = params.get(node_name(axis), {})
        ranges[SETPOINT_FIELDS[axis]] = (float(values.get('setpoint.min', -math.inf)),
                                         float(values.get('setpoint.max', math.inf)))
    return ranges


def check_setpoints(setpoints: Mapping[str, Iterable[float]],
                    params: Mapping[str, Mapping], source: str = 'set point') -> None:
    """
    Raise ValueError naming the first set point that is not finite or outside its range.

    :param setpoints: values per set-point name (``speed`` m/s, ``heading`` rad, ``depth`` m).
    :param source: what the values are, for the message (``--depth``, a schedule file).
    """
    ranges = setpoint_ranges(params)
    for name, values in setpoints.items():
        low, high = ranges[name]
        axis = next(axis for axis in AXES if SETPOINT_FIELDS[axis] == name)
        for value in values:
            if not (math.isfinite(value) and low <= value <= high):
                raise ValueError(f'{source}: {name} {value:g} is outside [{low:g}, {high:g}] '
                                 f'(setpoint.min/max of {node_name(axis)})')
