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

"""The launcher's real-time log, fed message by message (no timing involved)."""

from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.vehicle import Setpoints, VehicleState
from auv_mpc_ros.launcher.mission import held_scenario, Mission
from auv_mpc_ros.nodes import conversions
from auv_mpc_ros.nodes.conversions import NANOSECONDS
from auv_mpc_ros.nodes.step_result import step_message
import numpy as np

PERIOD = 0.2


def feed_state(mission: Mission, t: float) -> None:
    """Hand ``mission`` the odometry and actuators of the instant ``t`` (s)."""
    stamp = conversions.time_message(round(t * NANOSECONDS))
    state = VehicleState(down=1.0, u=1.54)
    mission._on_odom(conversions.state_to_odometry(state, stamp))
    mission._on_actuators(conversions.actuators_message(state, stamp))


def test_a_row_without_a_step_result_keeps_the_set_point_the_controller_flies(ros):
    # In real time the controllers' timers are not aligned with the log's rows: a row may
    # see no step result of an axis. It must keep the set point last flown (8 m, sent from
    # another shell), not fall back to the one this launcher sent (5 m).
    mission = ros.add(Mission(
        held_scenario(Setpoints(1.54, 0.0, 0.0), Setpoints(1.54, 0.0, 5.0), 10.0), PERIOD, 16,
        lockstep=False, from_topics=True, namespace=ros.ns, context=ros.context))
    depth = 2
    feed_state(mission, 0.0)
    flown = StepResult(input=0.1, status=StepStatus.UNCONSTRAINED, active_constraints=0,
                       solve_time=1e-4, slack=0.0)
    mission._on_step(depth, step_message(0, flown, 8.0))
    for k in range(1, 5):  # four more rows; no step result arrives in them
        feed_state(mission, k * PERIOD)
    logged = mission.trajectory('linear', 0.02, 1.0).setpoints[:, depth]
    assert logged.shape[0] >= 3
    np.testing.assert_array_equal(logged, np.full(logged.shape, 8.0))
