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

"""Random set points and states (hypothesis): the commands stay finite and within limits."""

import math

from auv_mpc_ros.core.state_integrity import PlausibilityBounds
from auv_mpc_ros.nodes import conversions
from auv_mpc_ros.nodes.controller_node import ControllerNode
from hypothesis import example, given, settings, strategies as st
from nav_msgs.msg import Odometry
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64


_numbers = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 1e308, math.pi, 2.0 * math.pi, 1e6, 1000.0,
     -50.0, 0.3, 1.5])


@pytest.mark.parametrize('axis, examples', [('depth', 100), ('steering', 30), ('speed', 30)])
def test_random_setpoints_and_states_keep_commands_finite_and_limited(ros, axis, examples):
    node = ros.add(ControllerNode(axis, namespace=ros.ns, context=ros.context))
    node.timer.cancel()
    low, high = node.params['limits.input_min'], node.params['limits.input_max']
    rate = node.params['limits.input_rate_max']
    bounds = PlausibilityBounds.from_params(node.params)
    published = []

    @settings(max_examples=examples, deadline=None, derandomize=True)
    @example(setpoint=math.nan, pose=[0.0] * 6 + [1.0], twist=[math.inf] * 6,
             actuators=[0.0] * 3, unit=False)
    @example(setpoint=1.5, pose=[0.0, 0.0, -10.0, 0.0, 0.0, 0.0, 1.0],
             twist=[1.5] + [0.0] * 5, actuators=[0.0, 0.0, 4.0], unit=True)
    @example(setpoint=1.5, pose=[5.0, 1.0, -12.0, 0.0, 0.1, 0.3, 1.0],
             twist=[1.2, 0.1, 0.0, 0.0, 0.02, 0.0], actuators=[0.2, -0.2, 8.0], unit=True)
    @given(setpoint=_numbers, pose=st.lists(_numbers, min_size=7, max_size=7),
           twist=st.lists(_numbers, min_size=6, max_size=6),
           actuators=st.lists(_numbers, min_size=3, max_size=3), unit=st.booleans())
    def check(setpoint, pose, twist, actuators, unit):
        node.setpoint_input.on_message(Float64(data=setpoint))
        stamp = conversions.time_message(node.get_clock().now().nanoseconds)
        joints = JointState(name=['rudder', 'stern_plane', 'propeller'],
                            position=actuators[:2] + [0.0], effort=[0.0, 0.0, actuators[2]])
        joints.header.stamp = stamp
        node.inputs._on_actuators(joints)
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id, odom.child_frame_id = conversions.ODOM_FRAME, conversions.BASE_FRAME
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = pose
        if unit and all(math.isfinite(v) for v in pose[3:]) and 0.0 < math.hypot(*pose[3:]):
            norm = math.hypot(*pose[3:])
            if math.isfinite(norm):
                q.x, q.y, q.z, q.w = (v / norm for v in pose[3:])
        v, w = odom.twist.twist.linear, odom.twist.twist.angular
        v.x, v.y, v.z, w.x, w.y, w.z = twist
        try:
            valid = not bounds.violation(conversions.odometry_to_state(odom))
        except ValueError:
            valid = False
        node.inputs._on_odom(odom)
        # An implausible (or non-finite) state is rejected: never the state flown.
        assert valid or node.inputs.stamp != conversions.nanoseconds(stamp)
        result = node.step()
        if result is not None:
            assert math.isfinite(result.input) and low <= result.input <= high
            if published:  # every command within the rate limit of the one before
                assert abs(result.input - published[-1]) <= rate + 1e-12
            published.append(result.input)
        if node.setpoint is not None:
            assert math.isfinite(node.setpoint)
            assert node.controller.setpoint_range[0] <= node.setpoint \
                <= node.controller.setpoint_range[1]
        assert node.state is None or (node.state.is_finite()
                                      and not bounds.violation(node.state))

    check()
    assert ros.context.ok() and node.rejected_setpoints > 0 and node.inputs.rejected > 0
    assert published  # some states were plausible and flown
