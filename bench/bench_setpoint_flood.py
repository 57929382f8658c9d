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
Floods against the controllers: set points (5 Hz kept, memory flat), then copies of the state.

Usage: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST python bench/bench_setpoint_flood.py
[--duration 10] [--rate 1000]``.  The three controller nodes run in real time
on one SingleThreadedExecutor in this process; a flooder child process (this
script with ``--flooder``) publishes on all three set-point topics at ``--rate`` Hz each
(a repeating mix: valid, NaN, out of range, +inf, valid) and a fresh state at
50 Hz.  Prints the commands each controller published on its node clock over
the flood against duration / Ts, the set points taken and rejected, the flood
rate reached, and the traced Python memory growth over the second half of the
flood.  :func:`flood` is also what ``test/test_fault_flood.py`` runs (shorter).

Then (``--state-duration``, 0 to skip) the state flood: a remus100 plant and the
three controllers in real time in this process, holding 10 m, while every
odom and actuators message of the plant goes out again through the plant's own
publishers (a relay or a network that redelivers: no second endpoint, which
would be the failsafe of a second publisher) as a duplicate at once, a copy
30 ms late, a copy 2 s late, and, one in five, a copy of another vehicle's
state stamped an hour ahead.  Prints the worst depth error and pitch of the
true state, the copies sent and what the controllers dropped, rejected, reset
and failsafed.  :func:`state_flood` is what ``test/test_fault_flood.py`` runs.
"""

import argparse
import collections
import copy
from dataclasses import dataclass
import math
import os
import signal
import subprocess
import sys
import time
import tracemalloc
from typing import Dict

from auv_mpc_ros import launcher
from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import default_params_file
from auv_mpc_ros.core.vehicle import Setpoints, VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from nav_msgs.msg import Odometry
import rclpy
from rclpy.clock import Clock, ClockType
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
    #: Commands published with flood traffic (a rejected set point) since the one before.
    flooded_commands: Dict[str, int]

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


def flood(duration: float, rate: float, namespace: str, min_flooded: int = 0,
          timeout: float = 60.0) -> FloodFigures:
    """
    Flood the three controllers of ``namespace`` for ``duration`` s at ``rate`` Hz per topic.

    The controllers are created here, in real time; the counts start once every
    controller has a state and a set point, and the memory growth (bytes) is
    that traced by tracemalloc between the middle and the end of the flood.
    After ``duration`` the flood goes on until each controller has published
    ``min_flooded`` commands with flood traffic since its previous one (a
    control loop that stalls under the flood never does), or ``timeout`` wall s.
    """
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    nodes = {axis: ControllerNode(axis, namespace=namespace, context=context) for axis in AXES}
    commands = {axis: [] for axis in AXES}  # (node-clock ns, set points rejected so far)
    for axis, node in nodes.items():
        executor.add_node(node)
        node.create_subscription(Float64, qos.COMMAND_TOPICS[axis],
                                 lambda _, axis=axis: commands[axis].append(
                                     (nodes[axis].get_clock().now().nanoseconds,
                                      nodes[axis].rejected_setpoints)),
                                 qos.reliable(100))

    def flooded() -> Dict[str, int]:
        counted = {axis: commands[axis][before[axis][1]:] for axis in AXES}
        return {axis: sum(1 for (_, a), (_, b) in zip(counted[axis], counted[axis][1:]) if b > a)
                for axis in AXES}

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
        deadline = time.monotonic() + timeout
        while clock.now().nanoseconds < end or (
                min(flooded().values()) < min_flooded and time.monotonic() < deadline):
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
        counts = {axis: sum(1 for t, _ in commands[axis][before[axis][1]:] if begin <= t < end)
                  for axis in AXES}
        return FloodFigures(
            duration=(end - begin) / 1e9, control_period=nodes['depth'].control_period,
            commands=counts, accepted=accepted,
            rejected={axis: node.rejected_setpoints - before[axis][0]
                      for axis, node in nodes.items()},
            published=int(published), flood_seconds=float(seconds), memory_growth=growth,
            flooded_commands=flooded())
    finally:
        if flooder.poll() is None:
            flooder.kill()
            flooder.wait()
        tracemalloc.stop()
        executor.shutdown()
        for node in nodes.values():
            node.destroy_node()
        rclpy.shutdown(context=context)


#: Copies of each state message: delay (s) after the original, or None for the future copy.
STATE_COPIES = {'duplicate': 0.0, 'late': 0.03, 'stale': 2.0}
#: One state message in this many also goes out stamped an hour ahead, with another state.
FUTURE_EVERY = 5
#: The other vehicle of the future-stamped copies (the issue's pitch of 0.99 rad, 50 m).
GHOST = VehicleState(down=50.0, pitch=0.99, u=1.5, stern_plane=0.2, thrust=11.0)
HELD_DEPTH = 10.0


@dataclass
class StateFloodFigures:
    """What a state flood did to a vehicle holding :data:`HELD_DEPTH`."""

    duration: float
    worst_depth_error: float
    worst_pitch: float
    copies: Dict[str, int]
    dropped: Dict[str, int]
    rejected: Dict[str, int]
    restarts: Dict[str, int]
    failsafe_entries: Dict[str, int]


class StateCopier:
    """
    Stands in for a plant publisher: publishes each message, then its copies.

    :param publisher: the plant's publisher (odom or actuators).
    :param ghost: the message of the other vehicle, restamped for the future copies.
    """

    def __init__(self, publisher, ghost):
        """Wrap ``publisher``; each kind of copy waits in its queue until :meth:`flush`."""
        self.publisher, self.ghost = publisher, ghost
        self.due = {kind: collections.deque() for kind in STATE_COPIES}
        self.copies = dict.fromkeys([*STATE_COPIES, 'future'], 0)
        self._count = 0

    def publish(self, message) -> None:
        """Publish ``message``, queue its copies, send the future one."""
        self.publisher.publish(message)
        now = time.monotonic()
        for kind, delay in STATE_COPIES.items():
            self.due[kind].append((now + delay, message))
        self._count += 1
        if self._count % FUTURE_EVERY == 0:
            future = copy.deepcopy(self.ghost)
            future.header.stamp = conversions.time_message(
                conversions.nanoseconds(message.header.stamp) + 3600 * conversions.NANOSECONDS)
            self.publisher.publish(future)
            self.copies['future'] += 1
        self.flush()

    def flush(self) -> None:
        """Send the copies that are due."""
        now = time.monotonic()
        for kind, queue in self.due.items():
            while queue and queue[0][0] <= now:
                self.publisher.publish(queue.popleft()[1])
                self.copies[kind] += 1


def run_relay(namespace: str, delay: float) -> None:
    """
    Republish odom and actuators of ``namespace`` ``delay`` s late from a second node, to SIGINT.

    The issue's attack from another process: the controllers see a second
    publisher on their state topics (their failsafe) and late copies (dropped).
    """
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('relay', namespace=namespace, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    due = collections.deque()
    try:
        for message_type, topic in ((Odometry, qos.ODOM_TOPIC), (JointState, qos.ACTUATORS_TOPIC)):
            publisher = node.create_publisher(message_type, topic, qos.STATE_QOS)
            node.create_subscription(
                message_type, topic, lambda message, publisher=publisher: due.append(
                    (time.monotonic() + delay, publisher, message)), qos.STATE_QOS)
        while not stop:
            executor.spin_once(timeout_sec=0.005)
            while due and due[0][0] <= time.monotonic():
                _, publisher, message = due.popleft()
                publisher.publish(message)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)


def state_flood(duration: float, namespace: str) -> StateFloodFigures:
    """
    Fly remus100 at 10 m for ``duration`` s in real time under the state flood.

    The worst depth error and |pitch| are those of the plant's true state,
    sampled after every callback, from the first command of every controller on.
    """
    context = Context()
    rclpy.init(context=context)
    held = Setpoints(speed=1.54, heading=0.0, depth=HELD_DEPTH)
    scenario = launcher.held_scenario(held, held, duration)
    nodes, executor = launcher.compose(context, default_params_file(), scenario, False,
                                       'remus100', namespace)
    plant = nodes[PLANT_NODE]
    controllers = {axis: nodes[node_name(axis)] for axis in AXES}
    stamp = conversions.time_message(0)
    copiers = [StateCopier(plant._odom_publisher, conversions.state_to_odometry(GHOST, stamp)),
               StateCopier(plant._actuator_publisher,
                           conversions.actuators_message(GHOST, stamp))]
    plant._odom_publisher, plant._actuator_publisher = copiers
    for copier in copiers:
        plant.create_timer(0.005, copier.flush, clock=Clock(clock_type=ClockType.STEADY_TIME))
    try:
        deadline = time.monotonic() + 30.0
        while not all(c.last_result for c in controllers.values()) \
                and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if not all(c.last_result for c in controllers.values()):
            raise RuntimeError('controllers did not start commanding')
        worst_error = worst_pitch = 0.0
        end = time.monotonic() + duration
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
            state = plant.plant.state
            worst_error = max(worst_error, abs(state.down - HELD_DEPTH))
            worst_pitch = max(worst_pitch, abs(state.pitch))
        copies = {kind: sum(c.copies[kind] for c in copiers) for kind in copiers[0].copies}
        return StateFloodFigures(
            duration=duration, worst_depth_error=worst_error, worst_pitch=worst_pitch,
            copies=copies,
            dropped={axis: c.inputs.dropped for axis, c in controllers.items()},
            rejected={axis: c.inputs.rejected for axis, c in controllers.items()},
            restarts={axis: c.inputs.restarts for axis, c in controllers.items()},
            failsafe_entries={axis: c.failsafe.entries for axis, c in controllers.items()})
    finally:
        plant._odom_publisher, plant._actuator_publisher = (c.publisher for c in copiers)
        launcher.close(executor, nodes)
        rclpy.shutdown(context=context)


def main() -> None:
    """Run one flood and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--duration', type=float, default=10.0, help='flood length (s)')
    parser.add_argument('--rate', type=float, default=1000.0,
                        help='set points per second on each topic')
    parser.add_argument('--flooder', metavar='NAMESPACE', default=None,
                        help='be the flooder child process on NAMESPACE')
    parser.add_argument('--relay', metavar='NAMESPACE', default=None,
                        help='be a relay process republishing the state of NAMESPACE 30 ms '
                             'late (a second publisher)')
    parser.add_argument('--state-duration', type=float, default=20.0,
                        help='length of the state flood (s; 0: none)')
    args = parser.parse_args()
    if args.flooder is not None:
        run_flooder(args.flooder, args.rate)
        return
    if args.relay is not None:
        run_relay(args.relay, 0.03)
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
    if args.state_duration <= 0.0:
        return
    state = state_flood(args.state_duration, f'/bench_state_flood_{os.getpid()}')
    print(f'state flood: {state.duration:.1f} s holding {HELD_DEPTH} m on remus100, copies '
          f'sent {state.copies}')
    print(f'worst depth error {state.worst_depth_error:.3f} m, worst |pitch| '
          f'{state.worst_pitch:.4f} rad ({math.degrees(state.worst_pitch):.2f} deg)')
    for axis in AXES:
        print(f'{axis:9s} dropped {state.dropped[axis]:5d}, rejected {state.rejected[axis]:5d}, '
              f'restarts {state.restarts[axis]}, failsafe entries '
              f'{state.failsafe_entries[axis]}')


if __name__ == '__main__':
    main()
