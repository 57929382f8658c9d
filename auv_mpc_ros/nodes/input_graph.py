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

"""Who publishes a controller node's inputs: one plant on the state topics, Float64 set points."""

from typing import Dict, List

from auv_mpc_ros.nodes import qos
from rclpy.node import Node

_SETPOINT_TYPE = 'std_msgs/msg/Float64'
_STATE_TOPICS = (qos.ODOM_TOPIC, qos.ACTUATORS_TOPIC)


class InputGraph:
    """
    Watch the publishers of a controller node's input topics.

    More than one publisher on ``odom`` or ``actuators`` (two plants, or a
    replay) is a state problem (the node's failsafe); a set-point publisher of
    the wrong type (invisible otherwise) is a warning.

    :param node: the controller node (graph queries, logger).
    :param setpoint_topic: its set-point topic.
    """

    def __init__(self, node: Node, setpoint_topic: str):
        """Start with no problem seen."""
        self._node, self._setpoint_topic = node, setpoint_topic
        self._problems: Dict[str, str] = {}

    def check(self) -> None:
        """Look at the publishers now; log each new problem (state ERROR, set point WARN)."""
        node = self._node
        problems = {}
        for topic in _STATE_TOPICS:
            name = node.resolve_topic_name(topic)
            publishers = node.get_publishers_info_by_topic(name)
            if len(publishers) > 1:
                nodes = sorted(f'{p.node_namespace.rstrip("/")}/{p.node_name}'
                               for p in publishers)
                problems[topic] = f'{len(publishers)} publishers on {name}: {nodes}'
        wrong = sorted({f'{p.node_namespace.rstrip("/")}/{p.node_name} ({p.topic_type})'
                        for p in node.get_publishers_info_by_topic(self._setpoint_topic)
                        if p.topic_type != _SETPOINT_TYPE})
        if wrong:
            problems['setpoint'] = (f'set-point publishers of the wrong type on '
                                    f'{self._setpoint_topic} (not {_SETPOINT_TYPE}): {wrong}')
        for key, problem in problems.items():
            if self._problems.get(key) != problem:
                log = node.get_logger().warn if key == 'setpoint' else node.get_logger().error
                log(problem)
        self._problems = problems

    def state_problems(self) -> List[str]:
        """Return the problems of the state topics at the last :meth:`check`."""
        return [self._problems[topic] for topic in _STATE_TOPICS if topic in self._problems]

    def setpoint_problems(self) -> List[str]:
        """Return the problem of the set-point topic at the last :meth:`check` (or none)."""
        return [self._problems['setpoint']] if 'setpoint' in self._problems else []

    def state_publishers(self) -> str:
        """Say how many publishers each state topic has now (for a node that hears none)."""
        node = self._node
        odom, actuators = (node.resolve_topic_name(topic) for topic in _STATE_TOPICS)
        return (f'{odom} has {node.count_publishers(odom)} publisher(s), {actuators} '
                f'{node.count_publishers(actuators)}')
