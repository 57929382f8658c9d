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

"""Test nodes that publish on the AUV topics (and record), shared by the node and fault tests."""

from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
import rclpy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64


class TopicProbe:
    """Publishers on /clock, odom, actuators, the set points and the commands of ``ros.ns``."""

    def __init__(self, ros):
        self.ros = ros
        self.node = ros.add(rclpy.create_node('probe', namespace=ros.ns, context=ros.context))
        node = self.node
        self.clock = node.create_publisher(Clock, qos.CLOCK_TOPIC, qos.CLOCK_QOS)
        self.odom = node.create_publisher(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
        self.actuators = node.create_publisher(JointState, qos.ACTUATORS_TOPIC, qos.STATE_QOS)
        self.setpoints = {axis: node.create_publisher(Float64, topic, qos.SETPOINT_QOS)
                          for axis, topic in qos.SETPOINT_TOPICS.items()}
        self.command_publishers = {axis: node.create_publisher(Float64, topic, qos.COMMAND_QOS)
                                   for axis, topic in qos.COMMAND_TOPICS.items()}

    def publish_state(self, state: VehicleState, nanoseconds: int) -> None:
        """Publish ``state`` on odom and actuators, both stamped ``nanoseconds``."""
        stamp = conversions.time_message(nanoseconds)
        self.odom.publish(conversions.state_to_odometry(state, stamp))
        self.actuators.publish(conversions.actuators_message(state, stamp))


#: Deep enough that the probe never drops a message of a test.
_RECORD_QOS = qos.reliable(1000)


class RecordingProbe(TopicProbe):
    """Test node: publishes states, clock and set points; records commands, statuses, logs."""

    def __init__(self, ros):
        super().__init__(ros)
        node = self.node
        self.commands = {axis: [] for axis in qos.COMMAND_TOPICS}
        for axis, topic in qos.COMMAND_TOPICS.items():
            node.create_subscription(Float64, topic, self.commands[axis].append, _RECORD_QOS)
        self.statuses = []
        node.create_subscription(DiagnosticArray, qos.DIAGNOSTICS_TOPIC,
                                 lambda array: self.statuses.extend(array.status), _RECORD_QOS)
        self.logs = []
        node.create_subscription(Log, '/rosout', self.logs.append, _RECORD_QOS)

    def set_clock(self, node, nanoseconds: int) -> None:
        # Published until it arrives: a first /clock can go out before discovery is done.
        message = Clock(clock=conversions.time_message(nanoseconds))
        assert self.ros.spin(lambda: self.clock.publish(message)
                             or node.get_clock().now().nanoseconds == nanoseconds)

    def feed(self, node, state: VehicleState, nanoseconds: int) -> None:
        """Set the clock and deliver a state stamped then to ``node``."""
        self.set_clock(node, nanoseconds)
        self.publish_state(state, nanoseconds)
        assert self.ros.spin(lambda: node.inputs.stamp == nanoseconds)

    def step(self, node, axis: str):
        """Step ``node`` once; return (result, the command published, its status)."""
        count, statuses = len(self.commands[axis]), len(self.statuses)
        result = node.step()
        assert self.ros.spin(lambda: len(self.commands[axis]) == count + 1 and any(
            s.name == node.get_fully_qualified_name() for s in self.statuses[statuses:]))
        status = [s for s in self.statuses[statuses:]
                  if s.name == node.get_fully_qualified_name()][-1]
        return result, self.commands[axis][-1].data, status

    def logged(self, node, level: int, text: str) -> bool:
        name = node.get_logger().name
        return self.ros.spin(lambda: any(log.name == name and log.level == level
                                         and text in log.msg for log in self.logs))


def values(status) -> dict:
    return {value.key: value.value for value in status.values}
