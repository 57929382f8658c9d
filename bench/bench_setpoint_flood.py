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
A set-point flood against the three controllers: the 5 Hz loop keeps its rate, memory stays flat.

Usage: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST python bench/bench_setpoint_flood.py
[--duration 10] [--rate 1000]``.  The three controller nodes run in real time
on one SingleThreadedExecutor in this process; a flooder child process (this
script with ``--flooder``) publishes on all three set-point topics at ``--rate`` Hz each
(a repeating mix: valid, NaN, out of range, +inf, valid) and a fresh state at
50 Hz.  Prints the commands each controller published on its node clock over
the flood against duration / Ts, the set points taken and rejected, the flood
rate reached, and the traced Python memory growth over the second half of the
flood.  :func:`flood` is also what ``test/test_fault_flood.py`` runs (shorter).
"""

import argparse
from dataclasses import dataclass
import math
import os
import signal
import subprocess
import sys
import time
import tracemalloc
from typing import Dict

from auv_mpc_ros.core.autopilot import AXES
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from nav_msgs.msg import Odometry
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: One cycle of the flood per axis: valid, NaN, above the range, +inf, valid.
FLOOD_CYCLE = {'speed': (1.2, math.nan, 99.0, math.inf, 1.3),
               'steering': (0.5, math.nan, 1e9, -math.inf, -0.5),
               'depth': (20.0, math.nan, 500.0, -1.0, 21.0)}
#: Rate of the state messages during the flood (Hz), as the plant's publish rate.
STATE_RATE = 50.0


@dataclass
class FloodFigures:
    """What one flood did: per-axis counts, rates and the memory growth."""

    duration: float
    control_period: float
    commands: Dict[str, int]
    accepted: Dict[str, int]
    rejected: Dict[str, int]
    published: int
    flood_seconds: float
    memory_growth: int

    @property
    def expected_commands(self) -> float:
        """Commands each controller should publish over the flood at 1 / Ts."""
        return self.duration / self.control_period

    @property
    def flood_rate(self) -> float:
        """Set points the flooder published per second per topic."""
        return self.published / len(AXES) / self.flood_seconds


def run_flooder(namespace: str, rate: float) -> None:
    """Publish the flood on ``namespace`` until SIGINT; print the count and the seconds."""
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('flooder', namespace=namespace, context=context)
    published = 0
    try:
        setpoints = {axis: node.create_publisher(Float64, qos.SETPOINT_TOPICS[axis],
                                                 qos.SETPOINT_QOS) for axis in AXES}
        odom = node.create_publisher(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
        actuators = node.create_publisher(JointState, qos.ACTUATORS_TOPIC, qos.STATE_QOS)
        state = VehicleState(u=1.5, down=10.0, thrust=6.0)
        period, state_every = 1.0 / rate, max(1, round(rate / STATE_RATE))
        start = time.monotonic()
        k = 0
        while not stop:
            if k % state_every == 0:
                stamp = node.get_clock().now().to_msg()
                odom.publish(conversions.state_to_odometry(state, stamp))
                actuators.publish(conversions.actuators_message(state, stamp))
            for axis in AXES:
                cycle = FLOOD_CYCLE[axis]
                setpoints[axis].publish(Float64(data=cycle[k % len(cycle)]))
            published += len(AXES)
            k += 1
            time.sleep(max(0.0, start + k * period - time.monotonic()))
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
        print(published, time.monotonic() - start, flush=True)


def flood(duration: float, rate: float, namespace: str) -> FloodFigures:
    """
    Flood the three controllers of ``namespace`` for ``duration`` s at ``rate`` Hz per topic.

    The controllers are created here, in real time; the counts start once every
    controller has a state and a set point, and the memory growth (bytes) is
    that traced by tracemalloc between the middle and the end of the flood.
    """
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    nodes = {axis: ControllerNode(axis, namespace=namespace, context=context) for axis in AXES}
    commands = {axis: [] for axis in AXES}
    for axis, node in nodes.items():
        executor.add_node(node)
        node.create_subscription(Float64, qos.COMMAND_TOPICS[axis],
                                 lambda _, axis=axis: commands[axis].append(
                                     nodes[axis].get_clock().now().nanoseconds),
                                 qos.reliable(100))
    flooder = subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), '--flooder', namespace, '--rate', str(rate)],
        stdout=subprocess.PIPE, text=True)
    tracemalloc.start()
    try:
        deadline = time.monotonic() + 30.0
        while not all(commands.values()) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if not all(commands.values()):
            raise RuntimeError(f'controllers did not start commanding: {commands}')
        clock = nodes['depth'].get_clock()
        begin = clock.now().nanoseconds
        before = {axis: (node.rejected_setpoints, len(commands[axis]))
                  for axis, node in nodes.items()}
        accepted = dict.fromkeys(AXES, 0)
        setpoints = {axis: node.setpoint for axis, node in nodes.items()}
        middle = None
        end = begin + round(duration * 1e9)
        while clock.now().nanoseconds < end:
            executor.spin_once(timeout_sec=0.05)
            for axis, node in nodes.items():
                if node.setpoint != setpoints[axis]:
                    accepted[axis] += 1
                    setpoints[axis] = node.setpoint
            if middle is None and clock.now().nanoseconds > begin + (end - begin) // 2:
                middle = tracemalloc.get_traced_memory()[0]
        growth = tracemalloc.get_traced_memory()[0] - middle
        flooder.send_signal(signal.SIGINT)
        published, seconds = flooder.communicate(timeout=30.0)[0].split()[-2:]
        counts = {axis: sum(1 for t in commands[axis][before[axis][1]:] if begin <= t < end)
                  for axis in AXES}
        return FloodFigures(
            duration=(end - begin) / 1e9, control_period=nodes['depth'].control_period,
            commands=counts, accepted=accepted,
            rejected={axis: node.rejected_setpoints - before[axis][0]
                      for axis, node in nodes.items()},
            published=int(published), flood_seconds=float(seconds), memory_growth=growth)
    finally:
        if flooder.poll() is None:
            flooder.kill()
            flooder.wait()
        tracemalloc.stop()
        executor.shutdown()
        for node in nodes.values():
            node.destroy_node()
        rclpy.shutdown(context=context)


def main() -> None:
    """Run one flood and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--duration', type=float, default=10.0, help='flood length (s)')
    parser.add_argument('--rate', type=float, default=1000.0,
                        help='set points per second on each topic')
    parser.add_argument('--flooder', metavar='NAMESPACE', default=None,
                        help='be the flooder child process on NAMESPACE')
    args = parser.parse_args()
    if args.flooder is not None:
        run_flooder(args.flooder, args.rate)
        return
    figures = flood(args.duration, args.rate, f'/bench_flood_{os.getpid()}')
    print(f'flood: {figures.duration:.1f} s at {figures.flood_rate:.0f} Hz per set-point topic '
          f'(asked {args.rate:.0f} Hz), {figures.published} set points in '
          f'{figures.flood_seconds:.1f} s')
    for axis in AXES:
        print(f'{axis:9s} commands {figures.commands[axis]:3d} (expected '
              f'{figures.expected_commands:.0f}), set-point changes seen '
              f'{figures.accepted[axis]:5d}, rejected {figures.rejected[axis]:5d}')
    print(f'traced memory growth over the second half: {figures.memory_growth / 1024:.1f} kB')


if __name__ == '__main__':
    main()
