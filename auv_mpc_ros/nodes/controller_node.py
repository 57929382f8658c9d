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
One MPC controller node per axis (speed, steering, depth), all from one class.

Each node wraps a core :class:`~auv_mpc_ros.core.autopilot.AxisController`:
it keeps the latest state (``odom`` + ``actuators``) and the latched set
point, and :meth:`ControllerNode.step` publishes the command and a
``/diagnostics`` status.  In real time, or with ``use_sim_time`` and an outside
``/clock``, a timer at ``control_period`` on the node clock calls ``step``.
In lockstep the plant publishes each control instant once (and repeats it
while it waits), so the node steps when the odometry and the actuator state of
a new stamp have both arrived, exactly once per stamp.

Faults (docs/failure_modes.md): bad set points and states are rejected and
reported WARN; states pass the checks of :mod:`~auv_mpc_ros.core.state_integrity`
(plausible, in stamp order, not ahead of the clock; a restarted plant needs
persistent evidence); a solver fallback is counted and reported WARN; with no
valid state for more than ``failsafe.hold_periods`` control periods the node
holds its last command (WARN), beyond ``failsafe.stale_periods``, with more than
one state publisher, and for the depth axis outside its envelope
(``envelope.*``), it moves to its ``failsafe.command`` and reports ERROR, then
resumes control bumplessly (the decisions: :mod:`~auv_mpc_ros.core.failsafe`).
Every command published keeps the input rate limit.  A step never raises out
of a callback.
"""

from dataclasses import replace
import functools
import math
import sys
import time
from typing import Dict, Optional

from auv_mpc_ros.core.autopilot import AXES, AxisController, build_axis_controller, node_name
from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.failsafe import Failsafe, failsafe_command, FailsafeMode, hold_command
from auv_mpc_ros.core.scenarios import SETPOINT_STATE_FIELDS
from auv_mpc_ros.core.state_integrity import Freshness, freshness, SlewGuard
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_params import check_change, check_controller_params
from auv_mpc_ros.nodes.conversions import NANOSECONDS
from auv_mpc_ros.nodes.diagnostics import diagnostic_array
from auv_mpc_ros.nodes.input_graph import InputGraph
from auv_mpc_ros.nodes.node_process import run_node
from auv_mpc_ros.nodes.params import declare_parameters, ParameterError, watch_parameters
from auv_mpc_ros.nodes.setpoint_input import REPORT_PERIOD, SetpointInput
from auv_mpc_ros.nodes.state_input import StateInput
from auv_mpc_ros.nodes.step_result import step_message
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType, JumpThreshold, TimeJump
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray

_WARN_PERIOD = REPORT_PERIOD  # s between repeated warnings
_GRAPH_PERIOD = 1.0  # steady s between two looks at the publishers of the input topics
_LEVELS = {StepStatus.UNCONSTRAINED: DiagnosticStatus.OK,
           StepStatus.CONSTRAINED: DiagnosticStatus.OK,
           StepStatus.FALLBACK: DiagnosticStatus.WARN}


class ControllerNode(Node):
    """
    MPC autopilot of one axis: set point + state in, command + diagnostics out.

    :param axis: ``speed``, ``steering`` or ``depth``.
    :param namespace: node namespace (``/auv`` by default).
    :param kwargs: passed to :class:`rclpy.node.Node` (``context``,
        ``cli_args``, ``parameter_overrides``, ...).
    """

    def __init__(self, axis: str, namespace: str = qos.NAMESPACE, **kwargs):
        """Declare the parameters, build the controller and wire the topics."""
        if axis not in AXES:
            raise ValueError(f'unknown axis {axis!r}; choose one of {AXES}')
        super().__init__(node_name(axis), namespace=namespace, **kwargs)
        self.axis = axis
        self.params = declare_parameters(self, node_name(axis))
        try:
            self.controller: AxisController = check_controller_params(axis, self.params)
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self.lockstep = self.params['lockstep']
        self.control_period = self.params['control_period']
        self.last_result: Optional[StepResult] = None
        #: The set point of the last MPC step (``setpoint`` may have changed since).
        self.flown_setpoint: Optional[float] = None
        #: Solver fallbacks since the start (the set point's and the state's counts are
        #: those of :attr:`setpoint_input` and :attr:`inputs`).
        self.fallbacks = 0
        #: The failsafe in force (``active``) and its ``entries`` since the start.
        self.failsafe = FailsafeMode(axis)
        self._output_field = SETPOINT_STATE_FIELDS[self.controller.setpoint_field]
        self._guard = SlewGuard(self.params['limits.input_min'], self.params['limits.input_max'],
                                self.params['limits.input_rate_max'])
        self._stepped_stamp = -1
        #: The set point; its subscriptions come first (see :class:`SetpointInput`).
        self.setpoint_input = SetpointInput(self, axis, lambda: self.controller,
                                            self._maybe_step_lockstep)
        #: The state stream: odom + actuators, checked and in stamp order.
        self.inputs = StateInput(self, self.params, self._maybe_step_lockstep, self._restart)
        #: The publishers of those inputs, looked at every second.
        self.graph = InputGraph(self, self.setpoint_input.topic)
        self._command_publisher = self.create_publisher(
            Float64, qos.COMMAND_TOPICS[axis], qos.COMMAND_QOS)
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
        self._step_publisher = self.create_publisher(
            Float64MultiArray, qos.STEP_TOPICS[axis], qos.STEP_QOS)
        self._last_report = (None, -math.inf)  # (level, message), wall time of /diagnostics
        self._throttle_diagnostics = False
        self._started = time.monotonic()
        self.timer = None if self.lockstep else self.create_timer(
            self.control_period, self._guarded_step)
        self.create_timer(_GRAPH_PERIOD, self.graph.check,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        # Sim time going back (a restarted simulation): the held state is from the future.
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1),
                          on_clock_change=False), post_callback=self._on_time_jump)
        watch_parameters(self, self.params, lambda params: check_change(
            axis, params, self.setpoint, self.state), self._rebuild)
        self.add_on_set_parameters_callback(self._refuse_clock_change)
        self.get_logger().info(
            f'{axis} MPC every {self.control_period} s, '
            + ('stepping on each lockstep instant' if self.lockstep else 'on the node clock'))

    def step(self) -> Optional[StepResult]:
        """
        One control step: publish the command for the coming period and the diagnostics.

        The MPC input; the last command held (status FALLBACK, diagnostics WARN)
        while the state is a little stale; a rate-limited move to the
        ``failsafe.command`` (diagnostics ERROR) while it is stale, the vehicle
        outside its envelope or the state published by more than one node.
        Returns the step result, or None (nothing commanded) while there is no
        state or no set point yet.
        """
        if self.state is None:
            self._publish_diagnostics(DiagnosticStatus.WARN,
                                      '; '.join(['waiting for state'] + self._problems()))
            self._warn_no_state()
            return None
        age = self._state_age()
        grade = freshness(age, self.control_period, self.params['failsafe.hold_periods'],
                          self.params['failsafe.stale_periods'])
        failsafe, reason = self.failsafe.reason(self.params, grade, age, self.state,
                                                self.graph.state_problems())
        if failsafe is not None:
            return self._command_failsafe(failsafe, reason, age)
        if self.failsafe.active is not None:
            self._resume()
        if grade is Freshness.HOLD:
            return self._hold(age)
        if self.setpoint is None and not self._hold_output():
            self._publish_diagnostics(DiagnosticStatus.WARN, '; '.join(
                [f'waiting for set point on {self.setpoint_input.topic}'] + self._problems()))
            return None
        result = self.controller.step(self.state, self.setpoint)
        command = self._guard.limit(result.input, self._actuator())
        if command != result.input:
            # Only when the state changed under the controller (another vehicle's actuator
            # after a reset): the controller goes on from what was published.
            self.controller.reset(command)
            result = replace(result, input=command, status=StepStatus.FALLBACK,
                             message=f'command {result.input:.6g} rate-limited to {command:.6g}')
        self.flown_setpoint = self.setpoint
        if result.status is StepStatus.FALLBACK:
            self.fallbacks += 1
            self.get_logger().warn(f'MPC fallback ({self.fallbacks} so far): {result.message}',
                                   throttle_duration_sec=_WARN_PERIOD)
        level = _LEVELS[result.status]
        if result.unreachable:  # the core's 'set point ... not reachable: ... at its limit'
            level = max(level, DiagnosticStatus.WARN)
            self.get_logger().warn(result.message, throttle_duration_sec=_WARN_PERIOD)
        messages = [result.message or result.status.name.lower()] + self._problems()
        if len(messages) > 1:
            level = max(level, DiagnosticStatus.WARN)
        return self._command(result, level, '; '.join(messages), age)

    @property
    def setpoint(self) -> Optional[float]:
        """Return the set point in force, or None before the first one."""
        return self.setpoint_input.value

    @property
    def rejected_setpoints(self) -> int:
        """Return how many set points were rejected since the start."""
        return self.setpoint_input.rejected

    @property
    def state(self) -> Optional[VehicleState]:
        """Return the newest valid state, or None before the first one."""
        return self.inputs.state

    def _state_age(self) -> float:
        # In lockstep the step runs on the state's arrival: the state is of this instant.
        return 0.0 if self.lockstep else self.inputs.age()

    def _actuator(self) -> float:
        return getattr(self.state, self.controller.command_field)

    def _warn_no_state(self) -> None:
        # A node that never hears its plant (not started, another namespace, DDS discovery
        # failing on an overloaded machine) must say so where the user looks: the log.
        waited = time.monotonic() - self._started
        if waited > self.params['failsafe.stale_periods'] * self.control_period:
            self.get_logger().warn(
                f'no state after {waited:.1f} s: nothing commanded; '
                f'{self.graph.state_publishers()}', throttle_duration_sec=_WARN_PERIOD)

    def _command_failsafe(self, failsafe: Failsafe, reason: str, age: float) -> StepResult:
        if self.failsafe.enter(failsafe):
            self.get_logger().error(
                f'failsafe ({failsafe.value}): {reason}; commanding '
                f'{self.controller.command_field} = {self.params["failsafe.command"]}',
                throttle_duration_sec=_WARN_PERIOD)
        result = failsafe_command(self.params, self._guard, self._actuator(), reason)
        return self._command(result, DiagnosticStatus.ERROR, result.message, age)

    def _hold(self, age: float) -> StepResult:
        result = hold_command(self.params, self._guard, self._actuator(), age)
        self.get_logger().warn(result.message, throttle_duration_sec=_WARN_PERIOD)
        return self._command(result, DiagnosticStatus.WARN, result.message, age)

    def _command(self, result: StepResult, level: bytes, message: str,
                 age: float) -> StepResult:
        """Publish the command of ``result`` (the last result now) and its diagnostics."""
        self.last_result = result
        self._command_publisher.publish(Float64(data=result.input))
        self._publish_diagnostics(level, message, result, age)
        return result

    def _resume(self) -> None:
        # Integrators (the controller memory) start over, bumpless from the last command.
        self.controller.reset(self._guard.last)
        self.get_logger().info(f'back from the failsafe ({self.failsafe.leave().value}): '
                               'MPC control resumed')

    def _hold_output(self) -> bool:
        """
        Hold the output as set point when none came and nobody is there to send one.

        That is after ``failsafe.setpoint_wait`` s with a state.  While a publisher is
        on the set-point topic its (latched) sample is on its way: across processes it
        can take seconds, and a lockstep plant waits for it.
        """
        first, wait = self.inputs.first_state_steady, self.params['failsafe.setpoint_wait']
        topic = self.setpoint_input.topic
        if first is None or time.monotonic() - first < wait or self.count_publishers(topic):
            return False
        self.setpoint_input.hold(getattr(self.state, self._output_field),
                                 f'no set point and no publisher on {topic} within {wait} s')
        return True

    def _problems(self):
        return [p for p in (self.setpoint_input.problem(), self.inputs.problem) if p] \
            + self.graph.setpoint_problems()

    def _publish_diagnostics(self, level: bytes, message: str,
                             result: Optional[StepResult] = None, age: float = math.nan) -> None:
        # The step result goes out every step; /diagnostics of the periodic steps every
        # diagnostics_period s, or at once when the level or the message changes.
        if result is not None:
            self._step_publisher.publish(step_message(
                self.inputs.stamp if self.lockstep else self.get_clock().now().nanoseconds,
                result, self.setpoint))
        now = time.monotonic()
        if self._throttle_diagnostics and (level, message) == self._last_report[0] \
                and now - self._last_report[1] < self.params['diagnostics_period']:
            return
        self._last_report = ((level, message), now)
        values: Dict[str, str] = {
            'axis': self.axis,
            'setpoint': f'{self.setpoint}',
            'setpoint_source': self.setpoint_input.source,
            'output': f'{getattr(self.state, self._output_field, math.nan)}',
            'state_age_s': f'{age:.3f}',
            'rejected_setpoints': str(self.setpoint_input.rejected),
            'rejected_states': str(self.inputs.rejected),
            'dropped_states': str(self.inputs.dropped),
            'restarts': str(self.inputs.restarts),
            'fallbacks': str(self.fallbacks),
            'mode': 'control' if self.failsafe.active is None else 'failsafe',
            'failsafe_entries': str(self.failsafe.entries),
        }
        if result is not None:
            values.update({'command': repr(result.input), 'status': result.status.name,
                           'solve_time_ms': f'{1e3 * result.solve_time:.3f}',
                           'active_constraints': str(result.active_constraints),
                           'slack': repr(result.slack)})
        # In lockstep the stamp names the instant (the state's stamp) the status belongs to.
        stamp = conversions.time_message(self.inputs.stamp) if self.lockstep \
            else self.get_clock().now().to_msg()
        self._diagnostics_publisher.publish(diagnostic_array(self, level, message, values, stamp))

    def _guarded_step(self) -> None:
        self._throttle_diagnostics = True  # the periodic steps; a direct step() always reports
        try:
            self.step()
        except Exception as error:  # noqa: B902 - a callback must never raise
            self.get_logger().error(f'control step failed: {error!r}',
                                    throttle_duration_sec=_WARN_PERIOD)
            self._publish_diagnostics(DiagnosticStatus.ERROR, f'control step failed: {error}')
        finally:
            self._throttle_diagnostics = False

    def _restart(self, why: str) -> None:
        # A restarted plant: start over, bumplessly from the actuator of the new state.
        self.controller.reset()
        self._guard.reset()
        self._stepped_stamp = -1

    def _on_time_jump(self, jump: TimeJump) -> None:
        if self.inputs.clock_jumped_back(-jump.delta.nanoseconds / NANOSECONDS):
            self.get_logger().warn('waiting for a new state')

    def _maybe_step_lockstep(self) -> None:
        # Also on each repeat of a lockstep instant: without a set point, the wait for one
        # ends (the output is held) while the plant waits.
        stamp = self.inputs.stamp
        if (self.lockstep and self.state is not None and stamp > self._stepped_stamp
                and (self.setpoint is not None or self._hold_output())):
            self._stepped_stamp = stamp
            self._guarded_step()

    def _refuse_clock_change(self, parameters) -> SetParametersResult:
        for parameter in parameters:
            if parameter.name == 'use_sim_time' and \
                    parameter.value != self.get_parameter('use_sim_time').value:
                return SetParametersResult(
                    successful=False,
                    reason='use_sim_time cannot change while the controller runs (its timer and '
                           'state stamps are on the node clock): restart it with '
                           f'-p use_sim_time:={str(parameter.value).lower()}')
        return SetParametersResult(successful=True)

    def _rebuild(self, params: Dict) -> None:
        previous, last = self.controller.controller.previous_input, self._guard.last
        controller = build_axis_controller(self.axis, params)
        controller.reset(previous)
        self.controller = controller
        self.inputs.configure(params)
        self._guard = SlewGuard(params['limits.input_min'], params['limits.input_max'],
                                params['limits.input_rate_max'])
        self._guard.reset(last)
        self.get_logger().info('parameters changed: controller rebuilt (bumpless)')


def _main(axis: str, args=None) -> int:
    return run_node(functools.partial(ControllerNode, axis), node_name(axis), args)


def main_speed(args=None) -> int:
    """Run the speed controller node until SIGINT / SIGTERM."""
    return _main('speed', args)


def main_steering(args=None) -> int:
    """Run the steering controller node until SIGINT / SIGTERM."""
    return _main('steering', args)


def main_depth(args=None) -> int:
    """Run the depth controller node until SIGINT / SIGTERM."""
    return _main('depth', args)


if __name__ == '__main__':
    # python -m auv_mpc_ros.nodes.controller_node AXIS [--ros-args ...]
    sys.exit(_main(sys.argv.pop(1)) if len(sys.argv) > 1 and sys.argv[1] in AXES
             else f'usage: {sys.argv[0]} {{{",".join(AXES)}}} [--ros-args ...]')
