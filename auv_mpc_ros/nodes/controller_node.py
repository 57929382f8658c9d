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

Faults (README "Failure modes"): bad set points and states are rejected and
reported WARN; a solver fallback is counted and reported WARN; with no valid
state for more than ``failsafe.stale_periods`` control periods, and for the
depth axis outside its envelope (``envelope.*``), the node publishes its
``failsafe.command`` and reports ERROR, then resumes control bumplessly from
that command with a reset controller.  A step never raises out of a callback.
"""

from dataclasses import replace
import enum
import functools
import math
import sys
from typing import Callable, Dict, Mapping, Optional, Tuple

from auv_mpc_ros.core.autopilot import AXES, AxisController, build_axis_controller, node_name
from auv_mpc_ros.core.controller import StepResult, StepStatus
from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.core.scenarios import SETPOINT_STATE_FIELDS
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.conversions import NANOSECONDS
from auv_mpc_ros.nodes.params import declare_parameters, ParameterError, run_node, \
    watch_parameters
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.clock import JumpThreshold, TimeJump
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

_WARN_PERIOD = 5.0  # s between repeated warnings
_LEVELS = {StepStatus.UNCONSTRAINED: DiagnosticStatus.OK,
           StepStatus.CONSTRAINED: DiagnosticStatus.OK,
           StepStatus.FALLBACK: DiagnosticStatus.WARN}


class Failsafe(enum.Enum):
    """Why a controller node commands its failsafe instead of the MPC input."""

    STALE = 'stale state'
    ENVELOPE = 'outside the envelope'


def _depth_envelope(params: Mapping, state: VehicleState, engaged: bool) -> str:
    """
    Say why the vehicle is outside the depth axis' envelope ('' when inside).

    Outside: |pitch| > ``envelope.abort_pitch`` or depth > ``setpoint.max`` +
    ``envelope.depth_margin``; once ``engaged``, both thresholds are lowered by
    their hysteresis, so control resumes only well inside.
    """
    abort_pitch = params['envelope.abort_pitch']
    deepest = params['setpoint.max'] + params['envelope.depth_margin']
    if engaged:
        abort_pitch -= params['envelope.pitch_hysteresis']
        deepest -= params['envelope.depth_hysteresis']
    if abs(state.pitch) > abort_pitch:
        return f'|pitch| {abs(state.pitch):.4f} rad above {abort_pitch:.4f} rad'
    if state.down > deepest:
        return f'depth {state.down:.2f} m below {deepest:.2f} m'
    return ''


def _check_envelope(params: Mapping) -> None:
    if not params['envelope.abort_pitch'] - params['envelope.pitch_hysteresis'] \
            > params['limits.pitch_max']:
        raise ValueError("parameters 'envelope.abort_pitch' - 'envelope.pitch_hysteresis' "
                         "must exceed 'limits.pitch_max' (the MPC's own pitch limit), got "
                         f"{params['envelope.abort_pitch']} - "
                         f"{params['envelope.pitch_hysteresis']} <= {params['limits.pitch_max']}")
    if not params['envelope.depth_hysteresis'] < params['envelope.depth_margin']:
        raise ValueError("parameter 'envelope.depth_hysteresis' must be below "
                         "'envelope.depth_margin' (control must resume below setpoint.max), "
                         f"got {params['envelope.depth_hysteresis']} >= "
                         f"{params['envelope.depth_margin']}")


#: Envelope protection per axis: reason to be outside (params, state, engaged) -> str.
ENVELOPES: Dict[str, Callable[[Mapping, VehicleState, bool], str]] = {'depth': _depth_envelope}
_AXIS_CHECKS: Dict[str, Callable[[Mapping], None]] = {'depth': _check_envelope}


def check_controller_params(axis: str, params: Mapping) -> AxisController:
    """
    Build the controller of ``axis`` and check the node's own cross-field rules.

    ``failsafe.command`` within the input limits; for depth, an envelope outside
    the MPC's pitch limit with a hysteresis that lets control resume.  Returns
    the controller; ValueError naming the parameter.
    """
    controller = build_axis_controller(axis, params)
    command, low, high = (params['failsafe.command'], params['limits.input_min'],
                          params['limits.input_max'])
    if not low <= command <= high:
        raise ValueError(f"parameter 'failsafe.command' ({command}) must lie within "
                         f'[limits.input_min, limits.input_max] = [{low}, {high}]')
    _AXIS_CHECKS.get(axis, lambda params: None)(params)
    return controller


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
        self.setpoint: Optional[float] = None
        self.state: Optional[VehicleState] = None
        self.last_result: Optional[StepResult] = None
        #: The set point of the last MPC step (``setpoint`` may have changed since).
        self.flown_setpoint: Optional[float] = None
        #: Counts since the start: bad set points and states ignored, solver fallbacks,
        #: entries into the failsafe.
        self.rejected_setpoints = 0
        self.rejected_states = 0
        self.fallbacks = 0
        self.failsafe_entries = 0
        #: Why the node commands its failsafe now (None: under MPC control).
        self.failsafe: Optional[Failsafe] = None
        self._envelope = ENVELOPES.get(axis)
        self._output_field = SETPOINT_STATE_FIELDS[self.controller.setpoint_field]
        self._setpoint_problem = ''
        self._state_problem = ''
        self._odom_state: Optional[VehicleState] = None
        self._odom_stamp = -1
        self._actuators = (0.0, 0.0, 0.0)
        self._actuator_stamp = -1
        self._stepped_stamp = -1
        self._state_stamp = 0
        # The set-point subscription comes first: when a set point and a state are ready
        # together the executor delivers them in creation order, set point first.
        self._setpoint_topic = self.create_subscription(
            Float64, qos.SETPOINT_TOPICS[axis], self._on_setpoint, qos.SETPOINT_QOS).topic_name
        self.create_subscription(JointState, qos.ACTUATORS_TOPIC,
                                 self._on_actuators, qos.STATE_QOS)
        self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom,
                                 qos.STATE_QOS)
        self._command_publisher = self.create_publisher(
            Float64, qos.COMMAND_TOPICS[axis], qos.COMMAND_QOS)
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
        self.timer = None if self.lockstep else self.create_timer(
            self.control_period, self._guarded_step)
        # Sim time going back (a restarted simulation): the held state is from the future.
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=None, min_backward=Duration(nanoseconds=-1),
                          on_clock_change=False), post_callback=self._on_time_jump)
        watch_parameters(self, self.params, functools.partial(check_controller_params, axis),
                         self._rebuild)
        self.get_logger().info(
            f'{axis} MPC every {self.control_period} s, '
            + ('stepping on each lockstep instant' if self.lockstep else 'on the node clock'))

    def step(self) -> Optional[StepResult]:
        """
        One control step: publish the command for the coming period and the diagnostics.

        The MPC input, or the ``failsafe.command`` (status FALLBACK, diagnostics
        ERROR) while the state is stale or the vehicle outside its envelope.
        Returns the step result, or None (nothing commanded) while there is no
        state or no set point yet.
        """
        if self.state is None:
            self._publish_diagnostics(DiagnosticStatus.WARN, 'waiting for state')
            return None
        # In lockstep the step runs on the state's arrival: the state is of this instant.
        age = 0.0 if self.lockstep else max(
            0.0, (self.get_clock().now().nanoseconds - self._state_stamp) / NANOSECONDS)
        failsafe, reason = self._failsafe_reason(age)
        if failsafe is not None:
            return self._command_failsafe(failsafe, reason, age)
        if self.failsafe is not None:
            self._resume()
        if self.setpoint is None:
            self._publish_diagnostics(DiagnosticStatus.WARN,
                                      f'waiting for set point on {self._setpoint_topic}')
            return None
        result = self.controller.step(self.state, self.setpoint)
        self.last_result, self.flown_setpoint = result, self.setpoint
        self._command_publisher.publish(Float64(data=result.input))
        if result.status is StepStatus.FALLBACK:
            self.fallbacks += 1
            self.get_logger().warn(f'MPC fallback ({self.fallbacks} so far): {result.message}',
                                   throttle_duration_sec=_WARN_PERIOD)
        level = _LEVELS[result.status]
        messages = [result.message or result.status.name.lower()]
        for problem in (self._setpoint_problem, self._state_problem):
            if problem:
                level = max(level, DiagnosticStatus.WARN)
                messages.append(problem)
        self._publish_diagnostics(level, '; '.join(messages), result, age)
        return result

    def _failsafe_reason(self, age: float) -> Tuple[Optional[Failsafe], str]:
        stale_after = self.params['failsafe.stale_periods'] * self.control_period
        if age > stale_after:
            return Failsafe.STALE, (f'no valid state for {age:.2f} s (more than '
                                    f'{stale_after:.2f} s)')
        if self._envelope is not None:
            reason = self._envelope(self.params, self.state, self.failsafe is not None)
            if reason:
                return Failsafe.ENVELOPE, reason
        return None, ''

    def _command_failsafe(self, failsafe: Failsafe, reason: str, age: float) -> StepResult:
        command = self.params['failsafe.command']
        if failsafe is not self.failsafe:
            self.failsafe_entries += self.failsafe is None
            self.failsafe = failsafe
            self.get_logger().error(
                f'failsafe ({failsafe.value}): {reason}; commanding '
                f'{self.controller.command_field} = {command}',
                throttle_duration_sec=_WARN_PERIOD)
        result = StepResult(command, StepStatus.FALLBACK, message=f'failsafe: {reason}')
        self.last_result = result
        self._command_publisher.publish(Float64(data=command))
        self._publish_diagnostics(DiagnosticStatus.ERROR, result.message, result, age)
        return result

    def _resume(self) -> None:
        # Integrators (the controller memory) start over, bumpless from the failsafe command.
        self.controller.reset(self.params['failsafe.command'])
        self.get_logger().info(f'back from the failsafe ({self.failsafe.value}): '
                               'MPC control resumed')
        self.failsafe = None

    def _publish_diagnostics(self, level: bytes, message: str,
                             result: Optional[StepResult] = None, age: float = math.nan) -> None:
        values: Dict[str, str] = {
            'axis': self.axis,
            'setpoint': f'{self.setpoint}',
            'output': f'{getattr(self.state, self._output_field, math.nan)}',
            'state_age_s': f'{age:.3f}',
            'rejected_setpoints': str(self.rejected_setpoints),
            'rejected_states': str(self.rejected_states),
            'fallbacks': str(self.fallbacks),
            'mode': 'control' if self.failsafe is None else 'failsafe',
            'failsafe_entries': str(self.failsafe_entries),
        }
        if result is not None:
            values.update({'command': repr(result.input), 'status': result.status.name,
                           'solve_time_ms': f'{1e3 * result.solve_time:.3f}',
                           'active_constraints': str(result.active_constraints),
                           'slack': repr(result.slack)})
        status = DiagnosticStatus(
            level=level, name=self.get_fully_qualified_name(), message=message,
            hardware_id=self.get_namespace().strip('/') or qos.NAMESPACE,
            values=[KeyValue(key=key, value=value) for key, value in values.items()])
        array = DiagnosticArray(status=[status])
        # In lockstep the stamp names the instant (the state's stamp) the status belongs to.
        array.header.stamp = conversions.time_message(self._state_stamp) if self.lockstep \
            else self.get_clock().now().to_msg()
        self._diagnostics_publisher.publish(array)

    def _guarded_step(self) -> None:
        try:
            self.step()
        except Exception as error:  # noqa: B902 - a callback must never raise
            self.get_logger().error(f'control step failed: {error!r}',
                                    throttle_duration_sec=_WARN_PERIOD)
            self._publish_diagnostics(DiagnosticStatus.ERROR, f'control step failed: {error}')

    def _on_setpoint(self, message: Float64) -> None:
        value = message.data
        low, high = self.controller.setpoint_range
        if not (math.isfinite(value) and low <= value <= high):
            self.rejected_setpoints += 1
            self._setpoint_problem = (f'rejected set point {value} on {self._setpoint_topic} '
                                      f'(accepted: finite, in [{low}, {high}])')
            self.get_logger().warn(self._setpoint_problem + '; previous set point kept',
                                   throttle_duration_sec=_WARN_PERIOD)
            return
        self._setpoint_problem = ''
        self.setpoint = float(wrap_angle(value)) if self.controller.controller.wrap_output \
            else value
        self._maybe_step_lockstep()

    def _on_actuators(self, message: JointState) -> None:
        try:
            self._actuators = conversions.actuator_values(message)
        except ValueError as error:
            self._reject_state(qos.ACTUATORS_TOPIC, error)
            return
        self._actuator_stamp = conversions.nanoseconds(message.header.stamp)
        self._update_state()

    def _on_odom(self, message: Odometry) -> None:
        stamp = conversions.nanoseconds(message.header.stamp)
        if self.lockstep and stamp == self._odom_stamp:
            return  # a repeat of the instant the plant is waiting on
        try:
            self._odom_state = conversions.odometry_to_state(message)
        except ValueError as error:
            self._reject_state(qos.ODOM_TOPIC, error)
            return
        self._odom_stamp = stamp
        self._update_state()

    def _update_state(self) -> None:
        if self._odom_state is None:
            return
        if self.lockstep and self._odom_stamp != self._actuator_stamp:
            return  # wait for the other half of the instant
        rudder, stern_plane, thrust = self._actuators
        self._state_problem = ''
        self.state = replace(self._odom_state, rudder=rudder, stern_plane=stern_plane,
                             thrust=thrust)
        if self._odom_stamp < self._state_stamp:
            # Time went back (a restarted plant or simulation): start over, bumplessly
            # from the actuator position of the new state.
            self.controller.reset()
            self._stepped_stamp = -1
            self.get_logger().warn(
                f'state time went back from {self._state_stamp / NANOSECONDS:.3f} s to '
                f'{self._odom_stamp / NANOSECONDS:.3f} s: controller reset')
        self._state_stamp = self._odom_stamp
        self._maybe_step_lockstep()

    def _on_time_jump(self, jump: TimeJump) -> None:
        self.controller.reset()
        self.state = self._odom_state = None
        self._odom_stamp = self._actuator_stamp = self._stepped_stamp = -1
        self._state_stamp = 0
        self.get_logger().warn(
            f'clock went back by {-jump.delta.nanoseconds / NANOSECONDS:.3f} s: controller '
            'reset, waiting for a new state')

    def _maybe_step_lockstep(self) -> None:
        if (self.lockstep and self.state is not None and self.setpoint is not None
                and self._state_stamp > self._stepped_stamp):
            self._stepped_stamp = self._state_stamp
            self._guarded_step()

    def _reject_state(self, topic: str, error: ValueError) -> None:
        self.rejected_states += 1
        self._state_problem = f'ignored {topic} message ({self.rejected_states} so far): {error}'
        self.get_logger().warn(self._state_problem + '; previous state kept',
                               throttle_duration_sec=_WARN_PERIOD)

    def _rebuild(self, params: Dict) -> None:
        previous = self.controller.controller.previous_input
        controller = build_axis_controller(self.axis, params)
        controller.reset(previous)
        self.controller = controller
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
