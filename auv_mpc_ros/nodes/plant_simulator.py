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
The plant-simulator node: a core plant behind the odom / actuators / cmd topics.

Real-time mode integrates on a steady-clock timer at ``publish_rate`` and
publishes the measured state each tick.  Lockstep mode (``lockstep: true``)
is simulated time, driven by this node, with the call sequence of the headless
:func:`~auv_mpc_ros.core.simulation.simulate`: at each control instant
t_k = k Ts it runs the instant hooks (the launcher publishes scheduled set
points there), measures the plant once, publishes ``/clock`` t_k, ``odom`` and
``actuators`` stamped t_k, then waits until every axis of ``lockstep_axes``
has sent its command and integrates Ts with them.  While it waits, a
steady-clock watchdog re-publishes the instant (controllers ignore repeated
stamps) and, after ``lockstep_timeout``, advances with the held commands.

Bad commands never reach the integrator: a NaN/inf command is ignored (the
actuator holds its last command), an out-of-range one is saturated by the
actuator model; both are counted, logged (throttled) and reported in the
plant's own ``/diagnostics`` status every ``diagnostics_period`` s (WARN while
they keep coming, ERROR once the plant has stopped).  A lost autopilot is the
vehicle's business too: once an actuator has had a command, more than
``command_stale_periods`` control periods of plant time without one put the
vehicle in its own failsafe (``vehicle_failsafe.*``: thrust zero, fins to the
rise position) with an ERROR status, until every actuator is commanded again.
"""

import copy
from dataclasses import replace
import functools
import math
import sys
import time
from typing import Callable, List, Mapping, Optional

from auv_mpc_ros.core.autopilot import AXES, COMMAND_FIELDS, node_name
from auv_mpc_ros.core.command_watch import command_ranges, CommandWatch
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.plants import initial_state, make_plant
from auv_mpc_ros.core.vehicle import Commands
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.diagnostics import diagnostic_array
from auv_mpc_ros.nodes.node_process import params_files, run_node
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from auv_mpc_ros.nodes.params import declare_parameters, ParameterError
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

_WARN_PERIOD = 5.0  # s between repeated warnings
_WAIT_REPORT = 1.0  # wall s a lockstep instant may wait for commands before a warning


def check_plant_params(params: Mapping, speed_params: Optional[Mapping] = None):
    """
    Build the plant ``params`` describe and check the step and lockstep settings.

    :param params: the plant_simulator parameters.
    :param speed_params: the speed_controller parameters (speed model of the linear plant).
    Returns the plant; raises ValueError naming the offending parameter.
    """
    plant = make_plant(params, speed_params)
    for name, duration in (('publish_rate', 1.0 / params['publish_rate']),
                           ('control_period', params['control_period'])):
        try:
            plant.steps_in(duration)
        except ValueError as error:
            raise ValueError(f'parameter {name!r}: {error}') from None
    unknown = sorted(set(params['lockstep_axes']) - set(AXES))
    if unknown:
        raise ValueError(f"parameter 'lockstep_axes': unknown axes {unknown}; "
                         f'choose from {list(AXES)}')
    ranges = command_ranges(params)
    for axis, field in COMMAND_FIELDS.items():
        low, high = ranges[axis]
        value = params[f'vehicle_failsafe.{field}']
        if not low <= value <= high:
            raise ValueError(f"parameter 'vehicle_failsafe.{field}' ({value}) must lie within "
                             f'the actuator range [{low}, {high}]')
    return plant


class PlantSimulator(Node):
    """
    Simulated vehicle: subscribes to cmd/*, publishes odom and actuators (and /clock).

    :param namespace: node namespace (``/auv`` by default).
    :param speed_params: speed_controller parameters for the linear plant's speed model
        (default: those of the installed params file).
    :param kwargs: passed to :class:`rclpy.node.Node` (``context``,
        ``cli_args``, ``parameter_overrides``, ...).
    """

    def __init__(self, namespace: str = qos.NAMESPACE, speed_params: Optional[Mapping] = None,
                 **kwargs):
        """Declare the parameters, build the plant and start the timer."""
        super().__init__(PLANT_NODE, namespace=namespace, **kwargs)
        self.params = declare_parameters(self, PLANT_NODE)
        try:
            self.plant = check_plant_params(
                self.params, load_params()[node_name('speed')] if speed_params is None
                else speed_params)
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self.lockstep = self.params['lockstep']
        self.control_period = self.params['control_period']
        self.plant.reset(initial_state(self.params, self.plant))
        state = self.plant.state
        #: Commands held by the actuators: the initial actuator positions until a command comes.
        self.commands = Commands(thrust=state.thrust, rudder=state.rudder,
                                 stern_plane=state.stern_plane)
        # The first step of a plant loads its compiled integrator (numba's cache, some
        # 0.3 s): a spare copy takes that step now, at start-up, not the first instant.
        copy.deepcopy(self.plant).step(self.commands, self.control_period)
        #: Non-finite commands ignored, and out-of-range ones saturated, since the start.
        self.rejected_commands = 0
        self.saturated_commands = 0
        self._reported = (0, 0)
        #: Actuator range of each axis (N or rad): commands outside it are saturated.
        self.command_ranges = command_ranges(self.params)
        #: The commands' ages and the vehicle failsafe they may call for.
        self.command_watch = CommandWatch(self.params)
        self.instant = 0
        #: True and measured state of the current lockstep instant.
        self.instant_state = self.instant_measured = None
        self._hooks: List[Callable[[float], None]] = []
        self._variances = {'position_variance': self.params['noise.position_std'] ** 2,
                           'angle_variance': self.params['noise.angle_std'] ** 2,
                           'linear_variance': self.params['noise.linear_velocity_std'] ** 2,
                           'angular_variance': self.params['noise.angular_velocity_std'] ** 2}
        self._odom_publisher = self.create_publisher(
            Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
        self._actuator_publisher = self.create_publisher(
            JointState, qos.ACTUATORS_TOPIC, qos.STATE_QOS)
        self._clock_publisher = self.create_publisher(
            ClockMessage, qos.CLOCK_TOPIC, qos.CLOCK_QOS) if self.lockstep else None
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
        for axis in AXES:
            self.create_subscription(Float64, qos.COMMAND_TOPICS[axis],
                                     functools.partial(self._on_command, axis), qos.COMMAND_QOS)
        self._waiting = set()
        self._wait_reported = False
        self._instant_messages = ()
        self._instant_started = self._last_sent = 0.0
        #: True once the plant has failed (diverged): it no longer steps or publishes.
        self.stopped = False
        self._stop_reason = ''
        #: Wall period of the steady-clock timer: real-time step, or lockstep watchdog (s).
        self.tick = 1.0 / self.params['publish_rate']
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.tick, self._on_watchdog if self.lockstep else self.step,
                          clock=steady)
        self.create_timer(self.params['diagnostics_period'], self.publish_diagnostics,
                          clock=steady)
        self._timeout = self.params['lockstep_timeout']
        self._started = False
        self.get_logger().info(
            f'{self.params["plant"]} plant, '
            + (f'lockstep every {self.control_period} s of sim time'
               if self.lockstep else f'real time at {self.params["publish_rate"]} Hz'))

    @property
    def time(self) -> float:
        """Return the simulated seconds since the start."""
        return self.plant.time

    def publish_diagnostics(self) -> None:
        """
        Publish the plant's /diagnostics status: counts of bad commands, stopped or not.

        Level ERROR once the plant has stopped, WARN when commands were ignored or
        saturated since the previous status, else OK.
        """
        counts = (self.rejected_commands, self.saturated_commands)
        news = [f'{new - old} {what}' for new, old, what in zip(
            counts, self._reported, ('non-finite commands ignored',
                                     'out-of-range commands saturated')) if new > old]
        self._reported = counts
        level, message = (DiagnosticStatus.ERROR, self._stop_reason) if self.stopped else \
            (DiagnosticStatus.ERROR, self._failsafe_reason()) if self.command_watch.stale_axes \
            else \
            (DiagnosticStatus.WARN, '; '.join(news)) if news else (DiagnosticStatus.OK, 'running')
        values = {'plant': self.params['plant'], 'time_s': f'{self.plant.time:.3f}',
                  'stopped': str(self.stopped), 'rejected_commands': str(counts[0]),
                  'saturated_commands': str(counts[1]),
                  'vehicle_failsafe': str(bool(self.command_watch.stale_axes)),
                  'stale_commands': ','.join(self.command_watch.stale_axes),
                  'waiting_for': ','.join(sorted(self._waiting))}
        self._diagnostics_publisher.publish(diagnostic_array(
            self, level, message, values, self.get_clock().now().to_msg()))

    def add_instant_hook(self, hook: Callable[[float], None]) -> None:
        """
        Call ``hook(t_k)`` at each lockstep instant before the state of t_k is measured.

        When it runs, :attr:`commands`, :attr:`instant_state` and
        :attr:`instant_measured` are still those of t_(k-1).
        """
        self._hooks.append(hook)

    def _publish(self, stamp, measured) -> None:
        self._odom_publisher.publish(
            conversions.state_to_odometry(measured, stamp, **self._variances))
        self._actuator_publisher.publish(conversions.actuators_message(measured, stamp))

    def applied_commands(self) -> Commands:
        """
        Return the commands the actuators get now: the held ones, or the vehicle failsafe.

        The failsafe while any actuator that has been commanded has had no finite
        command for more than ``command_stale_periods`` control periods of plant time.
        """
        watch = self.command_watch
        was = watch.stale_axes
        if watch.update(self.plant.time):
            if watch.stale_axes:
                self.get_logger().error(self._failsafe_reason())
            elif was:
                self.get_logger().info('every actuator commanded again: vehicle failsafe over')
            self.publish_diagnostics()
        return watch.applied(self.commands)

    def _failsafe_reason(self) -> str:
        watch = self.command_watch
        topics = [qos.COMMAND_TOPICS[axis] for axis in watch.stale_axes]
        failsafe = ', '.join(f'{field} {getattr(watch.failsafe, field)}'
                             for field in COMMAND_FIELDS.values())
        return (f'no command on {topics} for more than {watch.stale_after:.2f} s at t = '
                f'{self.plant.time:.3f} s: vehicle failsafe ({failsafe})')

    def step(self) -> None:
        """Real-time tick: integrate one publish period with the held commands, publish."""
        if self.stopped:
            return
        try:
            self.plant.step(self.applied_commands(), self.tick)
        except Exception as error:  # noqa: B902 - a diverged plant stops, the node lives on
            self._stop(error)
            return
        self._publish(self.get_clock().now().to_msg(), self.plant.measure())

    def _start_instant(self) -> None:
        t = self.instant * self.control_period
        for hook in self._hooks:
            hook(t)
        stamp = conversions.time_message(round(t * conversions.NANOSECONDS))
        self.instant_state = self.plant.state
        self.instant_measured = measured = self.plant.measure()
        self._instant_messages = (
            ClockMessage(clock=stamp),
            conversions.state_to_odometry(measured, stamp, **self._variances),
            conversions.actuators_message(measured, stamp))
        self._waiting = set(self.params['lockstep_axes'])
        self._instant_started = time.monotonic()
        self._wait_reported = False
        self._send_instant()

    def _send_instant(self) -> None:
        clock, odom, actuators = self._instant_messages
        if self._clock_publisher.get_subscription_count():  # volatile: none, nobody misses it
            self._clock_publisher.publish(clock)
        self._odom_publisher.publish(odom)
        self._actuator_publisher.publish(actuators)
        self._last_sent = time.monotonic()

    def _advance(self) -> None:
        try:
            self.plant.step(self.applied_commands(), self.control_period)
        except Exception as error:  # noqa: B902 - a diverged plant stops, the node lives on
            self._stop(error)
            return
        self.instant += 1
        self._start_instant()

    def _stop(self, error: Exception) -> None:
        self.stopped = True
        self._waiting = set()
        self._stop_reason = f'plant stopped at t = {self.plant.time:.3f} s: {error}'
        self.get_logger().error(self._stop_reason)
        self.publish_diagnostics()

    def _on_watchdog(self) -> None:
        if not self._started:
            # The first instant waits for the first tick, after the hooks have been added,
            # and for the nodes of the other processes to be connected (discovery).
            if not self._connected():
                return
            self._started = True
            self._start_instant()
            return
        if not self._waiting:
            return
        now = time.monotonic()
        if now - self._instant_started > self._timeout:
            self.get_logger().warn(
                f'lockstep: no command from {sorted(self._waiting)} within '
                f'{self._timeout} s at t = {self.plant.time:.3f} s; advancing with held commands',
                throttle_duration_sec=_WARN_PERIOD)
            self._waiting = set()
            self._advance()
            return
        if not self._wait_reported and now - self._instant_started > _WAIT_REPORT:
            self._wait_reported = True
            self.get_logger().warn(
                f'lockstep: waiting for the command of {sorted(self._waiting)} at t = '
                f'{self.plant.time:.3f} s (advancing without it after {self._timeout} s)',
                throttle_duration_sec=_WARN_PERIOD)
        if now - self._last_sent >= self.tick:
            self._send_instant()

    def _connected(self) -> bool:
        """
        Return True once ``lockstep_subscribers`` readers of odom are there.

        With any to wait for, the controllers are in other processes: also a
        publisher on the command topic of each of ``lockstep_axes``.
        """
        wanted = self.params['lockstep_subscribers']
        if wanted == 0:
            return True
        return (self._odom_publisher.get_subscription_count() >= wanted
                and all(self.count_publishers(self.resolve_topic_name(qos.COMMAND_TOPICS[axis]))
                        for axis in self.params['lockstep_axes']))

    def _on_command(self, axis: str, message: Float64) -> None:
        value = message.data
        low, high = self.command_ranges[axis]
        if not math.isfinite(value):
            self.rejected_commands += 1
            self.get_logger().warn(
                f'ignored non-finite {qos.COMMAND_TOPICS[axis]} command {value}; actuator holds',
                throttle_duration_sec=_WARN_PERIOD)
        else:
            if not low <= value <= high:
                self.saturated_commands += 1
                self.get_logger().warn(
                    f'{qos.COMMAND_TOPICS[axis]} command {value} outside [{low}, {high}]: '
                    'saturated by the actuator', throttle_duration_sec=_WARN_PERIOD)
            # The actuator model saturates it (the same plant as the headless simulator).
            self.commands = replace(self.commands, **{COMMAND_FIELDS[axis]: value})
            self.command_watch.commanded(axis, self.plant.time)
        if axis in self._waiting:
            self._waiting.discard(axis)
            if not self._waiting:
                self._advance()


def speed_model_params(args=None) -> dict:
    """
    Return the speed_controller parameters the linear plant takes its speed model from.

    Those of the installed params file, updated by every ``--params-file`` among
    the ROS arguments of ``args`` (or sys.argv): the same files that feed the nodes.
    """
    params = load_params()[node_name('speed')]
    for path in params_files(args):
        params.update(load_params(path).get(node_name('speed'), {}))
    return params


def main(args=None) -> int:
    """Run the plant-simulator node until SIGINT / SIGTERM."""
    try:
        speed_params = speed_model_params(args)
    except (OSError, ValueError) as error:
        print(f'{PLANT_NODE}: ' + ' '.join(str(error).split()), file=sys.stderr)  # one line
        return 1
    return run_node(functools.partial(PlantSimulator, speed_params=speed_params), PLANT_NODE,
                    args)


if __name__ == '__main__':
    sys.exit(main())
