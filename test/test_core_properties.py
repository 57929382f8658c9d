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

"""Property tests: whatever numbers reach a controller, its command is finite and legal."""

import math

from auv_mpc_ros.core.autopilot import Autopilot, AXES, COMMAND_FIELDS, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.vehicle import Setpoints, STATE_FIELDS, VehicleState
from hypothesis import given, settings, strategies as st

PARAMS = load_params()
AUTOPILOT = Autopilot.from_params(PARAMS)
LIMITS = {axis: (PARAMS[node_name(axis)]['limits.input_min'],
                 PARAMS[node_name(axis)]['limits.input_max']) for axis in AXES}

anything = st.floats(allow_nan=True, allow_infinity=True)
plausible = st.floats(min_value=-50.0, max_value=50.0)
values = st.one_of(anything, plausible, st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1e300]))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.lists(values, min_size=len(STATE_FIELDS),
                                   max_size=len(STATE_FIELDS)),
                          st.tuples(values, values, values)), min_size=1, max_size=8))
def test_commands_stay_finite_and_within_limits(sequence):
    AUTOPILOT.reset()
    for state_values, (speed, heading, depth) in sequence:
        state = VehicleState(*state_values)
        commands, results = AUTOPILOT.step(state, Setpoints(speed, heading, depth))
        for axis in AXES:
            command = getattr(commands, COMMAND_FIELDS[axis])
            lower, upper = LIMITS[axis]
            assert math.isfinite(command) and lower <= command <= upper
            assert isinstance(results[axis].status, StepStatus)
    # And it still controls afterwards: a clean state gives a clean, non-fallback step.
    AUTOPILOT.reset()
    _, results = AUTOPILOT.step(VehicleState(u=1.54, thrust=4.3, down=5.0),
                                Setpoints(1.54, 0.0, 5.0))
    assert all(result.status is not StepStatus.FALLBACK for result in results.values())
