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
``auv_mpc_setpoint``: publish one latched set point and exit.

``auv_mpc_setpoint depth 30``, ``auv_mpc_setpoint heading 90 --deg``,
``auv_mpc_setpoint speed 1.2``.  The value is checked against the bounds of
the params file before anything is published; the publisher waits (bounded)
for a subscription to match and stays up a little longer so that late
joiners still receive the transient-local sample.
"""

import argparse
import math
import os
import sys
from typing import Optional, Sequence

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.setpoint_range import check_setpoints
from auv_mpc_ros.entry_points import INTERRUPTED
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.node_process import check_ros_arguments, error_line, spin_until
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Float64


def checked_value(name: str, value: float, degrees: bool, params_file=None) -> float:
    """
    Return the set point to publish (SI units), or raise ValueError saying why not.

    :param name: ``speed`` (m/s), ``heading`` (rad, compass) or ``depth`` (m).
    :param degrees: ``value`` is a heading in degrees.
    :param params_file: params file with the ``setpoint.min/max`` bounds (default: installed).
    """
    if degrees:
        if name != 'heading':
            raise ValueError('--deg applies to heading only')
        value = math.radians(value)
    check_setpoints({name: [value]}, load_params(params_file), f'{name} set point')
    return value


def publish_latched(name: str, value: float, namespace: str, match_timeout: float,
                    linger: float, args: Optional[Sequence[str]] = None) -> bool:
    """
    Publish ``value`` on ``<namespace>/setpoint/<name>`` (latched); True if a subscriber matched.

    Waits up to ``match_timeout`` s for a matching subscription, then keeps the
    publisher alive for ``linger`` s (wall time).
    """
    context = Context()
    rclpy.init(args=args, context=context)
    node = None
    executor = SingleThreadedExecutor(context=context)
    try:
        node = rclpy.create_node('setpoint_cli', namespace=namespace, context=context)
        executor.add_node(node)
        publisher = node.create_publisher(Float64, qos.SETPOINT_TOPICS[qos.SETPOINT_AXES[name]],
                                          qos.SETPOINT_QOS)
        publisher.publish(Float64(data=value))
        matched = spin_until(executor, lambda: publisher.get_subscription_count() > 0,
                             match_timeout)
        if matched:
            publisher.wait_for_all_acked(Duration(seconds=match_timeout))
        spin_until(executor, lambda: False, linger)  # late joiners get the latched sample
        return matched
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``auv_mpc_setpoint``: 0 on success, 1 on a bad value."""
    argv = list(sys.argv if argv is None else ['auv_mpc_setpoint', *argv])
    parser = argparse.ArgumentParser(
        prog='auv_mpc_setpoint', description='Publish one latched AUV set point and exit.')
    parser.add_argument('name', choices=sorted(qos.SETPOINT_AXES),
                        help='speed (m/s) | heading (rad, compass: 0 = north, clockwise) | '
                             'depth (m, positive down)')
    parser.add_argument('value', type=float)
    parser.add_argument('--deg', action='store_true', help='heading given in degrees')
    parser.add_argument('--namespace', default='/' + qos.NAMESPACE)
    parser.add_argument('--params-file', default=None,
                        help='params file with the set-point bounds (default: installed)')
    parser.add_argument('--timeout', type=float, default=5.0,
                        help='seconds to wait for a subscriber (default 5)')
    parser.add_argument('--linger', type=float, default=1.0,
                        help='seconds to keep the latched sample up afterwards (default 1)')
    args = parser.parse_args(remove_ros_args(argv)[1:])
    try:
        namespace = qos.checked_namespace(args.namespace)
        check_ros_arguments(argv)
        value = checked_value(args.name, args.value, args.deg, args.params_file)
    except (OSError, ValueError) as error:
        print(f'auv_mpc_setpoint: {error_line(error)}', file=sys.stderr)
        return 1
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        matched = publish_latched(args.name, value, namespace, args.timeout, args.linger, argv)
    except _rclpy.RCLError as error:
        print(f'auv_mpc_setpoint: {error_line(error)}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return INTERRUPTED
    topic = f'{namespace.rstrip("/")}/{qos.SETPOINT_TOPICS[qos.SETPOINT_AXES[args.name]]}'
    print(f'published {args.name} = {value} on {topic}'
          + ('' if matched else ' (no subscriber yet; it stays latched only while published)'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
