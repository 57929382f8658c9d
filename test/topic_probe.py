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

"""A test node that publishes on the AUV topics, shared by the node and fault tests."""

from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from nav_msgs.msg import Odometry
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
