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

"""The ``/diagnostics`` status every node of the package publishes: one status per array."""

from typing import Mapping

from auv_mpc_ros.nodes import qos
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node


def diagnostic_array(node: Node, level: bytes, message: str, values: Mapping[str, str],
                     stamp: Time) -> DiagnosticArray:
    """
    Return the status of ``node`` (its full name; its namespace as the hardware id).

    :param level: ``DiagnosticStatus.OK``, ``WARN`` or ``ERROR``.
    :param values: the key-value pairs, in their order.
    :param stamp: the header stamp (the node clock's now, or the lockstep instant's).
    """
    status = DiagnosticStatus(
        level=level, name=node.get_fully_qualified_name(), message=message,
        hardware_id=node.get_namespace().strip('/') or qos.NAMESPACE,
        values=[KeyValue(key=key, value=value) for key, value in values.items()])
    array = DiagnosticArray(status=[status])
    array.header.stamp = stamp
    return array
