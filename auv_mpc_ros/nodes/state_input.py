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
The state a controller node flies on: ``odom`` + ``actuators``, checked and in stamp order.

Each message must convert (finite, unit quaternion, REP 105 frames), be
plausible (``plausibility.*``) and pass its topic's
:class:`~auv_mpc_ros.core.state_integrity.StampGate` (no duplicate, late or
future stamp; a restarted plant only on persistent evidence).  In real time
the newest odometry joins the newest actuator positions; in lockstep only the
two halves of one instant (equal stamps) make a state.
"""

import time
from typing import Callable, Mapping, Optional, Union

from auv_mpc_ros.core.state_integrity import NANOSECONDS, PlausibilityBounds, StampGate, \
    StampRules, Verdict
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.state_halves import Half, Joined, StateHalves
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState

_WARN_PERIOD = 5.0  # s between repeated warnings
_TOPICS = (qos.ODOM_TOPIC, qos.ACTUATORS_TOPIC)


def _odometry_part(message: Odometry) -> VehicleState:
    conversions.check_frames(message)
    return conversions.odometry_to_state(message)


#: The half of a state each topic carries, and its reading (ValueError if it cannot).
_PARTS = {qos.ODOM_TOPIC: (Half.ODOMETRY, _odometry_part),
          qos.ACTUATORS_TOPIC: (Half.ACTUATORS, conversions.actuator_state)}


class StateInput:
    """
    Subscribe ``node`` to odom and actuators; keep the newest valid, plausible, ordered state.

    :param node: the controller node (clock, logger, subscriptions).
    :param params: its parameters (``plausibility.*``, ``state_integrity.*``, ``lockstep``).
    :param on_state: called after each new state (in lockstep, also on each repeat of it).
    :param on_restart: called with the reason when the plant restarted (the state time
        went back and stayed there, or the clock jumped back): the controller starts over.
    """

    def __init__(self, node: Node, params: Mapping, on_state: Callable[[], None],
                 on_restart: Callable[[str], None]):
        """Build the checks and create the two subscriptions (actuators first)."""
        self._node, self._on_state, self._on_restart = node, on_state, on_restart
        self.lockstep = params['lockstep']
        #: The newest state (None before the first) and its (odom) stamp (ns).
        self.state: Optional[VehicleState] = None
        self.stamp = 0
        #: Counts since the start: messages rejected (bad, implausible, ahead of the clock),
        #: dropped (duplicate or out-of-order stamp), plant restarts.
        self.rejected = self.dropped = self.restarts = 0
        #: The newest rejection ('' once a state is in again).
        self.problem = ''
        #: Steady seconds of the first state (None: none yet).
        self.first_state_steady: Optional[float] = None
        #: The accepted halves of a state: in lockstep one instant's, else the newest two.
        self._halves = StateHalves(by_stamp=self.lockstep, keep=1)
        self._stamps = dict.fromkeys(_TOPICS, -1)
        self._arrivals = dict.fromkeys(_TOPICS, 0)
        self._gates = {}
        self.configure(params)
        node.create_subscription(JointState, qos.ACTUATORS_TOPIC, self._on_actuators,
                                 qos.STATE_QOS)
        node.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom, qos.STATE_QOS)

    def configure(self, params: Mapping) -> None:
        """Take new ``plausibility.*`` / ``state_integrity.*`` values; the stamps seen stay."""
        self._plausibility = PlausibilityBounds.from_params(params)
        # Lockstep stamps are sim time on a wall-clock node: no future check there.
        self.rules = StampRules.from_params(params, stamps_on_receiver_clock=not self.lockstep)
        gates = {topic: StampGate(self.rules) for topic in _TOPICS}
        for topic, gate in self._gates.items():
            gates[topic].newest = gate.newest
        self._gates = gates

    def age(self) -> float:
        """Seconds on the node clock since the oldest stamp or arrival of the two halves."""
        now = self._node.get_clock().now().nanoseconds
        oldest = min(*self._stamps.values(), *self._arrivals.values())
        return max(0.0, (now - oldest) / NANOSECONDS)

    def clock_jumped_back(self, seconds: float) -> bool:
        """
        Start over after the clock went back by ``seconds``, unless rate-limited.

        Returns whether it did (the held state is dropped: it is from the future).
        """
        steady = time.monotonic()
        if not all(gate.reset_allowed(steady) for gate in self._gates.values()):
            self._node.get_logger().warn(f'clock went back by {seconds:.3f} s: reset '
                                         f'rate-limited (one per {self.rules.reset_interval} s)')
            return False
        for gate in self._gates.values():
            gate.restarted(None, steady)
        self.state = None
        self._halves.clear()
        self._stamps = dict.fromkeys(_TOPICS, -1)
        self.stamp = 0
        self._restarted(f'clock went back by {seconds:.3f} s')
        return True

    def _on_actuators(self, message: JointState) -> None:
        self._take(qos.ACTUATORS_TOPIC, message)

    def _on_odom(self, message: Odometry) -> None:
        self._take(qos.ODOM_TOPIC, message)

    def _take(self, topic: str, message: Union[Odometry, JointState]) -> None:
        """Check one half of a state (``topic``'s message) and join it to the other."""
        stamp = conversions.nanoseconds(message.header.stamp)
        if self.lockstep and stamp == self._gates[topic].newest:
            self._on_state()  # a repeat of the instant the plant is waiting on
            return
        half, read = _PARTS[topic]
        try:
            part = read(message)
            self._check_plausible(part)
        except ValueError as error:
            self._reject(topic, error)
            return
        verdict = self._admit(topic, stamp)
        if verdict is None:
            return
        if verdict is Verdict.RESTART and topic == qos.ODOM_TOPIC:  # the state's own time
            self._restarted(f'state time went back from {self.stamp / NANOSECONDS:.3f} s '
                            f'to {stamp / NANOSECONDS:.3f} s and stayed there')
        joined = self._halves.add(half, stamp, part)
        if joined is not None:
            self._join(joined)

    def _check_plausible(self, state: VehicleState) -> None:
        violation = self._plausibility.violation(state)
        if violation:
            raise ValueError(f'implausible state: {violation}')

    def _admit(self, topic: str, stamp: int) -> Optional[Verdict]:
        """Pass ``stamp`` through the topic's gate; None (counted, reported) if dropped."""
        now = self._node.get_clock().now().nanoseconds
        verdict = self._gates[topic].admit(stamp, now, time.monotonic())
        if verdict.accepted:
            self._arrivals[topic] = now
            self._stamps[topic] = stamp
            return verdict
        if verdict is Verdict.FUTURE:
            self._reject(topic, ValueError(
                f'stamp {stamp / NANOSECONDS:.3f} s is {(stamp - now) / NANOSECONDS:.3f} s '
                'ahead of the clock'))
        elif not self.lockstep or verdict is not Verdict.DUPLICATE:
            self.dropped += 1
            self._node.get_logger().warn(
                f'dropped {topic} message ({self.dropped} so far): stamp '
                f'{stamp / NANOSECONDS:.3f} s is {verdict.value}',
                throttle_duration_sec=_WARN_PERIOD)
        return None

    def _join(self, joined: Joined) -> None:
        self.problem = ''
        self.stamp, self.state = joined
        if self.first_state_steady is None:
            self.first_state_steady = time.monotonic()
        self._on_state()

    def _restarted(self, why: str) -> None:
        self.restarts += 1
        self._node.get_logger().warn(f'{why}: plant restarted, controller reset')
        self._on_restart(why)

    def _reject(self, topic: str, error: ValueError) -> None:
        self.rejected += 1
        self.problem = f'ignored {topic} message ({self.rejected} so far): {error}'
        self._node.get_logger().warn(self.problem + '; previous state kept',
                                     throttle_duration_sec=_WARN_PERIOD)
