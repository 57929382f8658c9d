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
The per-step result of a controller as a message: ``step/<axis>`` (std_msgs/Float64MultiArray).

One message per control step, published with the command, for loggers (the
launcher's mission): the instant it belongs to and what the MPC did, as
numbers, in the order of :data:`STEP_FIELDS` (the layout's one dimension is
labelled with them).  /diagnostics stays the human-facing health report at
about 1 Hz.
"""

import math
from typing import Dict, Optional

from auv_mpc_ros.core.control_law import StepResult
from auv_mpc_ros.nodes.conversions import NANOSECONDS
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

#: Fields of a step message: stamp (s, the state's in lockstep), command (N or rad), set
#: point flown (NaN: none), StepStatus value, solve time (s), active constraints, slack.
STEP_FIELDS = ('stamp', 'command', 'setpoint', 'status', 'solve_time', 'active_constraints',
               'slack')
_LAYOUT = [MultiArrayDimension(label=','.join(STEP_FIELDS), size=len(STEP_FIELDS),
                               stride=len(STEP_FIELDS))]


def step_message(stamp_nanoseconds: int, result: StepResult,
                 setpoint: Optional[float]) -> Float64MultiArray:
    """Return the step message of ``result`` for the instant ``stamp_nanoseconds``."""
    message = Float64MultiArray(data=[
        stamp_nanoseconds / NANOSECONDS, float(result.input),
        math.nan if setpoint is None else float(setpoint), float(result.status.value),
        float(result.solve_time), float(result.active_constraints), float(result.slack)])
    message.layout.dim = _LAYOUT
    return message


def step_values(message: Float64MultiArray) -> Dict[str, float]:
    """Return the fields of a step message by name; ValueError if it is not one."""
    if len(message.data) != len(STEP_FIELDS):
        raise ValueError(f'a step message has {len(STEP_FIELDS)} values, got '
                         f'{len(message.data)}')
    return dict(zip(STEP_FIELDS, message.data))
