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
The identification experiment over the topics of a running vehicle (``auv_mpc_identify --ros``).

The node sits between the three controllers and the plant (or a real vehicle's
actuator driver), whose command inputs are remapped to ``cmd_dithered/*``::

    plant_simulator --ros-args -r cmd/thrust:=cmd_dithered/thrust \
        -r cmd/rudder:=cmd_dithered/rudder -r cmd/stern_plane:=cmd_dithered/stern_plane

It publishes the set points (the operating point, and the slow set-point PRBS of
the axis under test), takes each controller's ``cmd/<actuator>``, adds the dither
of the current :class:`~auv_mpc_ros.core.identification_experiment.Phase` to the
axis under test, clips it to the actuator limits, passes the others through
unchanged and publishes them on ``cmd_dithered/<actuator>``.  It records the state
(``odom`` + ``actuators``, joined by stamp) and the command sent at each control
instant, as the headless experiment does.  Each command of the axis under test is
one control instant (the dither's clock); in lockstep the controllers answer every
instant once, so the k-th command after the first belongs to the state k Ts after the
first one's.  In real time the controllers' timers jitter: the states (at the plant's
publish rate) and the commands are resampled onto the uniform grid of the control period.
Leaving the envelope stops the dither (commands pass through, set points back to
the operating point) and ends the experiment with the reason.
"""

import math
import time
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from auv_mpc_ros.core.autopilot import AXES, COMMAND_FIELDS, SETPOINT_FIELDS
from auv_mpc_ros.core.greybox import SUBSTEPS
from auv_mpc_ros.core.identification import IdentificationError, Segment
from auv_mpc_ros.core.identification_experiment import Envelope, Phase, Recording
from auv_mpc_ros.core.vehicle import Setpoints, VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.state_halves import Half, Joined, StateHalves
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

NODE_NAME = 'identification_experiment'
#: Where the dithered commands go (the plant's ``cmd/*`` remapped there), per axis.
DITHERED_TOPICS = {axis: f'cmd_dithered/{COMMAND_FIELDS[axis]}' for axis in AXES}


class IdentificationExperiment(Node):
    """
    Fly ``phases`` through the controllers' commands; collect one Segment per phase.

    :param operating: the operating point; a None depth or heading is taken from the
        first state (the vehicle identified where it is).
    :param limits: (low, high) of each axis' command, the dithered one is clipped to.
    :param lockstep: the plant runs in lockstep (instants k Ts, each answered once).
    """

    def __init__(self, phases: Sequence[Phase], limits: Mapping[str, Tuple[float, float]],
                 period: float, depth: Optional[float], heading: Optional[float],
                 lockstep: bool, envelope: Envelope = Envelope(),
                 namespace: str = qos.NAMESPACE, context: Optional[Context] = None):
        """Create the subscriptions (state first) and the publishers; wait for a state."""
        super().__init__(NODE_NAME, namespace=namespace, context=context)
        self.phases, self.limits, self.period = list(phases), dict(limits), period
        self.lockstep, self.envelope = lockstep, envelope
        self._depth, self._heading = depth, heading
        self.segments: List[Segment] = []
        self.error = ''
        #: Wall time (monotonic s) of the newest state; None before the first.
        self.last_state_time: Optional[float] = None
        self._halves = StateHalves()
        self._states: Dict[int, VehicleState] = {}
        self._newest: Optional[VehicleState] = None
        self._newest_instant = 0
        self._newest_stamp = 0
        self._operating: Optional[Setpoints] = None
        self._phase = 0
        self._k = 0           # instant of the current phase
        self._instant: Optional[int] = None  # plant instant of the current command
        #: Per recorded phase: the recording, the commands sent (instant of the phase,
        #: plant instant or state stamp, value) and, in real time, the states (stamp, state).
        self._pending: List[tuple] = []
        self._recording: Optional[tuple] = None
        self._sent: Dict[str, float] = {}
        self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom,
                                 qos.STATE_QOS)
        self.create_subscription(JointState, qos.ACTUATORS_TOPIC, self._on_actuators,
                                 qos.STATE_QOS)
        self._command_publishers = {axis: self.create_publisher(
            Float64, DITHERED_TOPICS[axis], qos.COMMAND_QOS) for axis in AXES}
        self._setpoint_publishers = {axis: self.create_publisher(
            Float64, qos.SETPOINT_TOPICS[axis], qos.SETPOINT_QOS) for axis in AXES}
        for axis in AXES:
            self.create_subscription(Float64, qos.COMMAND_TOPICS[axis],
                                     lambda message, axis=axis: self._on_command(axis, message),
                                     qos.COMMAND_QOS)

    @property
    def finished(self) -> bool:
        """Return True once every phase is recorded (or the experiment ended in an error)."""
        return bool(self.error) or (self._phase >= len(self.phases) and not self._pending
                                    and self._recording is None)

    def _on_actuators(self, message: JointState) -> None:
        self._take(Half.ACTUATORS, conversions.actuator_state, qos.ACTUATORS_TOPIC, message)

    def _on_odom(self, message: Odometry) -> None:
        self._take(Half.ODOMETRY, conversions.odometry_to_state, qos.ODOM_TOPIC, message)

    def _take(self, half: Half, read: Callable[[object], VehicleState], topic: str,
              message) -> None:
        """Read one half of a state (``topic``'s message); a state once both are in."""
        try:
            part = read(message)
        except ValueError as error:
            self._fail(f'bad {topic} message: {error}')
            return
        joined = self._halves.add(half, conversions.nanoseconds(message.header.stamp), part)
        if joined is not None:
            self._joined(joined)
        self._finish_segments()

    def _joined(self, joined: Joined) -> None:
        stamp, state = joined
        self._newest, self._newest_stamp = state, stamp
        self._newest_instant = round(stamp / conversions.NANOSECONDS / self.period)
        self.last_state_time = time.monotonic()
        if self.lockstep:
            self._states[self._newest_instant] = state
        elif self._recording is not None:
            self._recording[2].append((stamp, state))
        self._start()
        self._check_envelope(state)

    def _start(self) -> None:
        if self._operating is not None or not self.phases:
            return
        first = self._newest
        self._operating = Setpoints(
            speed=self.phases[0].speed,
            depth=first.down if self._depth is None else self._depth,
            heading=first.yaw if self._heading is None else self._heading)
        self.get_logger().info(
            f'identification: {len(self.phases)} phases around depth '
            f'{self._operating.depth:.2f} m, heading {math.degrees(self._operating.heading):.1f}'
            ' deg; the plant must take its commands from ' + ', '.join(DITHERED_TOPICS.values()))
        self._publish_setpoints()

    def _publish_setpoints(self) -> None:
        setpoints = self._operating
        if self._phase < len(self.phases) and not self.error:
            setpoints = self.phases[self._phase].setpoints(self._operating, self._k)
        for axis in AXES:
            value = float(getattr(setpoints, SETPOINT_FIELDS[axis]))
            if self._sent.get(axis) != value:
                self._sent[axis] = value
                self._setpoint_publishers[axis].publish(Float64(data=value))

    def _check_envelope(self, state: VehicleState) -> None:
        if self.error or self._recording is None:
            return  # settling towards the operating point is not held to the envelope
        why = self.envelope.violation(state, self._operating)
        if why:
            phase = self.phases[self._phase]
            self._fail(f'experiment aborted ({phase.axis} at {phase.speed:g} m/s, '
                       f't = {self._k * self.period:.1f} s of the phase): {why}')

    def _fail(self, why: str) -> None:
        if not self.error:
            self.error = why
            self.get_logger().error(why + '; the commands now pass through undithered')
            if self._operating is not None:
                self._publish_setpoints()

    def _on_command(self, axis: str, message: Float64) -> None:
        value = message.data
        running = self._operating is not None and not self.error and \
            self._phase < len(self.phases)
        if running and axis == self.phases[self._phase].axis and math.isfinite(value):
            value = self._dithered(value)
        self._command_publishers[axis].publish(Float64(data=float(value)))

    def _dithered(self, command: float) -> float:
        phase = self.phases[self._phase]
        if self._instant is None:  # the command answers the newest instant (one hop less)
            self._instant = self._newest_instant
        value = phase.command(command, self._k, self.limits[phase.axis])
        if self._k == phase.settle:
            self._check_wiring()
            if self.error:
                return command
            self._recording = (Recording(phase, self.period), [],
                               [(self._newest_stamp, self._newest)])
        if self._recording is not None:
            # The instant in lockstep; in real time the stamp of the newest state.
            when = self._instant if self.lockstep else self._newest_stamp
            self._recording[1].append((self._k, when, value))
        self._k += 1
        self._instant += 1
        if self._k == phase.instants:
            self._pending.append(self._recording)
            self._recording = None
            self._phase += 1
            self._k = 0
        self._publish_setpoints()
        self._finish_segments()
        return value

    def _check_wiring(self) -> None:
        """Fail unless the plant takes the dithered commands and only those."""
        for axis in AXES:
            direct = self.count_subscribers(self.resolve_topic_name(qos.COMMAND_TOPICS[axis]))
            if not self._command_publishers[axis].get_subscription_count() or direct > 1:
                self._fail(
                    f'the plant does not take its {COMMAND_FIELDS[axis]} command from '
                    f'{DITHERED_TOPICS[axis]} ({direct - 1} other subscriber(s) on '
                    f'{qos.COMMAND_TOPICS[axis]}): start it with -r '
                    f'{qos.COMMAND_TOPICS[axis]}:={DITHERED_TOPICS[axis]} (and the other axes)')
                return

    def _finish_segments(self) -> None:
        """Turn each recorded phase into a Segment once the states of its instants are in."""
        while self._pending and not self.error:
            recording, sent, states = self._pending[0]
            if self.lockstep:
                if not all(instant in self._states for _, instant, _ in sent):
                    return
                for k, instant, value in sent:
                    recording.add(k, self._states[instant], value)
                length = None
            else:
                length = self._resample(recording, sent, states)
            try:
                self.segments.append(recording.segment(length))
            except IdentificationError as error:
                self._fail(f'{recording.phase.axis} at {recording.phase.speed:g} m/s: {error}')
                return
            self._pending.pop(0)
            if not self.lockstep:
                continue
            active = self._pending + ([self._recording] if self._recording else [])
            oldest = min((i for _, entries, _ in active for _, i, _ in entries),
                         default=self._newest_instant)
            for instant in [i for i in self._states if i < oldest]:
                del self._states[instant]

    def _resample(self, recording: Recording, sent, states) -> int:
        """
        Record real-time data on the uniform grid of the control period; return its length.

        The grid starts at the first command; at each grid time the newest state and
        the command last sent (the controllers' timers jitter, the plant integrates
        at its publish rate whatever the command's arrival).
        """
        stamps = np.array([stamp for stamp, _ in states])
        sent_stamps = np.array([stamp for _, stamp, _ in sent])
        step = round(self.period * conversions.NANOSECONDS)
        grid = sent_stamps[0] + step * np.arange(len(sent))
        grid = grid[grid + step <= stamps[-1]]
        settle = recording.phase.settle
        field = COMMAND_FIELDS[recording.phase.axis]
        positions = np.array([getattr(state, field) for _, state in states])
        sub = np.round(np.linspace(0.0, step, SUBSTEPS + 1)).astype(np.int64)
        for j, t in enumerate(grid):
            state = states[int(np.searchsorted(stamps, t, side='right')) - 1][1]
            value = sent[int(np.searchsorted(sent_stamps, t, side='right')) - 1][2]
            # The fin's measured path inside the sample (the plant publishes faster).
            path = positions[np.searchsorted(stamps, t + sub, side='right') - 1]
            recording.add(settle + j, state, value, path)
        return grid.size


def fly_over_ros(phases: Sequence[Phase], limits: Mapping[str, Tuple[float, float]],
                 period: float, lockstep: bool, namespace: str,
                 depth: Optional[float] = None, heading: Optional[float] = None,
                 envelope: Envelope = Envelope(), stall_timeout: float = 10.0) -> List[Segment]:
    """
    Fly the experiment over the topics of a running vehicle; return its segments.

    Runs :class:`IdentificationExperiment` in a private rclpy context until every
    phase is recorded.  IdentificationError when the vehicle leaves the envelope,
    or no state comes for ``stall_timeout`` wall seconds (none at all: nothing
    publishes ``odom`` and ``actuators`` in ``namespace``).
    """
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    node = IdentificationExperiment(phases, limits, period, depth, heading, lockstep, envelope,
                                    qos.checked_namespace(namespace).lstrip('/') or '/',
                                    context)
    executor.add_node(node)
    started = time.monotonic()
    try:
        while not node.finished:
            executor.spin_once(timeout_sec=0.05)
            last = node.last_state_time if node.last_state_time is not None else started
            if time.monotonic() - last > stall_timeout:
                topics = f'{node.get_namespace().rstrip("/")}/{qos.ODOM_TOPIC}'
                raise IdentificationError(
                    f'no state on {topics} and {qos.ACTUATORS_TOPIC} for {stall_timeout:g} s '
                    + ('(none at all: is plant_simulator running in this namespace and '
                       'ROS_DOMAIN_ID?)' if node.last_state_time is None else
                       f'after {len(node.segments)} of {len(phases)} phases'))
        if node.error:
            raise IdentificationError(node.error)
        return node.segments
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
