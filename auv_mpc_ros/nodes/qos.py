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
Topic names and QoS profiles of the AUV interface, one definition for every node.

Names are relative (they resolve under the node namespace, ``/auv`` by
default) except ``/clock`` and ``/diagnostics``, which are global by ROS
convention.  Set points are latched: RELIABLE + TRANSIENT_LOCAL on both the
publisher and the subscription (a volatile end on either side would silently
drop the latched sample).
"""

from auv_mpc_ros.core.autopilot import AXES, COMMAND_FIELDS, SETPOINT_FIELDS
from auv_mpc_ros.core.config import DEFAULT_NAMESPACE
from rclpy.exceptions import InvalidNamespaceException
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rclpy.validate_namespace import validate_namespace

#: Default namespace of every node (relative form).
NAMESPACE = DEFAULT_NAMESPACE.strip('/')
ODOM_TOPIC = 'odom'
ACTUATORS_TOPIC = 'actuators'
CLOCK_TOPIC = '/clock'
DIAGNOSTICS_TOPIC = '/diagnostics'
#: Axis of each set-point name (speed, heading, depth).
SETPOINT_AXES = {SETPOINT_FIELDS[axis]: axis for axis in AXES}
#: Set-point topic per axis: setpoint/speed, setpoint/heading, setpoint/depth.
SETPOINT_TOPICS = {axis: f'setpoint/{SETPOINT_FIELDS[axis]}' for axis in AXES}
#: Command topic per axis: cmd/thrust, cmd/rudder, cmd/stern_plane.
COMMAND_TOPICS = {axis: f'cmd/{COMMAND_FIELDS[axis]}' for axis in AXES}
#: Per-step controller results per axis (:mod:`auv_mpc_ros.nodes.step_result`).
STEP_TOPICS = {axis: f'step/{axis}' for axis in AXES}


def checked_namespace(namespace: str) -> str:
    """
    Return ``namespace`` in absolute form, or raise ValueError saying why it is not one.

    A relative namespace (``auv``) is taken from the root, as rclpy does.
    """
    absolute = '/' + namespace.lstrip('/') if namespace else namespace
    try:
        validate_namespace(absolute)
    except InvalidNamespaceException as error:
        reason = str(error).splitlines()[0].split(':', 1)[-1].strip().rstrip(':')
        raise ValueError(f'invalid namespace {namespace!r}: {reason}') from None
    return absolute


def reliable(depth: int, durability=DurabilityPolicy.VOLATILE) -> QoSProfile:
    """Return a RELIABLE, KEEP_LAST ``depth`` profile with ``durability``."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE, durability=durability)


#: Odometry and actuator state: reliable, the last 10 samples.
STATE_QOS = reliable(10)
#: Set points: latched (a late subscriber still gets the last one).
SETPOINT_QOS = reliable(1, DurabilityPolicy.TRANSIENT_LOCAL)
#: The controllers' second set-point subscription: matches volatile publishers too
#: (``ros2 topic pub`` defaults to volatile, which a transient-local subscription refuses).
SETPOINT_VOLATILE_QOS = reliable(1)
#: Actuator commands: reliable, only the newest matters.
COMMAND_QOS = reliable(1)
#: /clock: reliable publisher, compatible with rclpy's best-effort TimeSource subscription.
CLOCK_QOS = reliable(1)
#: /diagnostics, as diagnostic_updater publishes it.
DIAGNOSTICS_QOS = reliable(10)
#: Step results: reliable, every one matters to a logger; transient-local, so that the
#: results published before a logger in another process is matched reach it too.
STEP_QOS = reliable(100, DurabilityPolicy.TRANSIENT_LOCAL)
#: A logger's subscriptions: deep enough that a busy executor loses nothing in lockstep.
LOG_QOS = reliable(1000)
#: A logger's subscriptions of the step results (the history of a late match too).
STEP_LOG_QOS = reliable(1000, DurabilityPolicy.TRANSIENT_LOCAL)
