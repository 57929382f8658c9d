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
The set point of a controller node: from latched and volatile publishers, checked.

Two subscriptions on ``setpoint/<name>``: a transient-local one, which gets a
latched publisher's last sample however late the controller starts, and a
volatile one, which also matches volatile publishers (``ros2 topic pub``
defaults to volatile, and a transient-local subscription refuses those).  A
latched sample reaches both and counts once.  A set point that is not finite
or outside the axis' range is rejected (the previous one stays); a heading is
wrapped, with a warning beyond 2 pi.  A rejection stays reported for
:data:`REPORT_PERIOD` seconds.
"""

import functools
import math
import time
from typing import Callable, Optional

from auv_mpc_ros.core.autopilot import AxisController
from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.nodes import qos
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Float64

#: Seconds between repeated warnings, and how long a rejection stays reported.
REPORT_PERIOD = 5.0


class SetpointInput:
    """
    The set point of ``axis`` on ``node``, with the counts and the problem to report.

    :param node: the controller node (subscriptions, logger).
    :param axis: ``speed``, ``steering`` or ``depth``.
    :param controller: returns the node's current controller (set-point range, wrapping).
    :param on_setpoint: called after each accepted set point.
    """

    def __init__(self, node: Node, axis: str, controller: Callable[[], AxisController],
                 on_setpoint: Callable[[], None]):
        """Create the two subscriptions, before any other of the node (see the note)."""
        # The executor delivers a set point and a state that are ready together in the
        # order their subscriptions were created: set point first.
        self._node, self._controller, self._on_setpoint = node, controller, on_setpoint
        #: The set point in force (None: none yet) and where it comes from: 'topic', or
        #: 'held' (the output when none came, see :meth:`hold`).
        self.value: Optional[float] = None
        self.source = ''
        #: Set points rejected since the start.
        self.rejected = 0
        self._problem = ('', -math.inf)
        self._last_sample = ('', None)
        # A volatile publisher is heard by the volatile subscription: rclpy's default
        # "incompatible QoS ... no messages will be received" warning of the latched one
        # would be false.
        self.topic = node.create_subscription(
            Float64, qos.SETPOINT_TOPICS[axis], functools.partial(self._on_sample, 0),
            qos.SETPOINT_QOS, event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=lambda event: None)).topic_name
        node.create_subscription(Float64, qos.SETPOINT_TOPICS[axis],
                                 functools.partial(self._on_sample, 1), qos.SETPOINT_VOLATILE_QOS)

    def problem(self) -> str:
        """Return the newest set-point problem, '' once :data:`REPORT_PERIOD` s have passed."""
        problem, seen = self._problem
        return problem if time.monotonic() - seen < REPORT_PERIOD else ''

    def hold(self, output: float, why: str) -> None:
        """Take ``output`` (clipped to the range, wrapped) as the set point, saying ``why``."""
        controller = self._controller()
        low, high = controller.setpoint_range
        if controller.controller.wrap_output:
            output = float(wrap_angle(output))
        self.value, self.source = min(max(output, low), high), 'held'
        self._node.get_logger().warn(f'{why}: holding the current {controller.setpoint_field} '
                                     f'{self.value:.4g}')

    def on_message(self, message: Float64) -> None:
        """Check and take one set-point message."""
        value = message.data
        controller = self._controller()
        low, high = controller.setpoint_range
        if not (math.isfinite(value) and low <= value <= high):
            self.rejected += 1
            self._report(f'rejected set point {value} on {self.topic} (accepted: finite, in '
                         f'[{low}, {high}])', '; previous kept')
            return
        self._problem = ('', -math.inf)
        if controller.controller.wrap_output:
            wrapped = float(wrap_angle(value))
            if abs(value) > 2.0 * math.pi:
                self._report(f'heading set point {value} rad is more than 2 pi (degrees typed '
                             f'as radians?): wrapped to {wrapped:.4f} rad', '')
            value = wrapped
        self.value, self.source = value, 'topic'
        self._on_setpoint()

    def _on_sample(self, subscription: int, message: Float64) -> None:
        # A transient-local publisher reaches both subscriptions: the value just taken from
        # the other one, arriving again, is that sample (and skipping it changes nothing).
        value, previous = message.data.hex(), self._last_sample
        self._last_sample = (value, subscription)
        if previous[0] == value and previous[1] != subscription:
            self._last_sample = ('', None)
            return
        self.on_message(message)

    def _report(self, problem: str, suffix: str) -> None:
        self._problem = (problem, time.monotonic())
        self._node.get_logger().warn(problem + suffix, throttle_duration_sec=REPORT_PERIOD)
