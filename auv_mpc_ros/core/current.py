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
The horizontal ocean current in the earth frame, from the sway velocity over ground.

The autopilot's set points and its fin designs are through the water (the
paper's u is the surge speed through the water, and fin lift grows with it),
while the navigation sensors measure velocity over ground.  A port-starboard
symmetric hull in straight flight has no sway velocity through the water, so
there its sway velocity over ground is the current's component across the
hull, v_c = -sin(psi) c_N + cos(psi) c_E.  The observer filters that component
of its earth-frame estimate (c_N, c_E) towards the measured sway with the
steady-state Kalman gain of a random walk seen through the sensor's noise, and
leaves the component along the hull alone: only a heading change makes it
observable (a full Kalman filter of (c_N, c_E) would learn it from the heading
sensor's noise, through the wide prior of the unseen component).  In a turn the
hull sideslips through the water, so the observer only holds its estimate while
the yaw rate exceeds :data:`STRAIGHT_YAW_RATE`.  After a turn the surge
component u_c = cos(theta) (cos(psi) c_N + sin(psi) c_E) is known: a current met
ahead or astern after a turn is told from a drag error, which a ground-speed
sensor alone cannot do.  A component never seen across the hull stays 0.

Every controller node runs its own observer on the vehicle state it receives
(no messages between the nodes); headless, the :class:`~auv_mpc_ros.core.autopilot.Autopilot`
gives its three axes one when theirs are alike.  Same filter, same states: they all agree.
"""

import math

from .vehicle import VehicleState

#: Largest |yaw rate| (rad/s) of straight flight, where the sway over ground is current:
#: the steady-turn sideslip is 0.4 (m/s)/(rad/s) on remus100, 2.4 on the pitch-stable
#: variant, so below it the sway through the water is under 0.025 m/s.
STRAIGHT_YAW_RATE = 0.01


class CurrentObserver:
    """
    Estimate the NED horizontal current (m/s) from the sway over ground of straight flight.

    ``update(state)`` takes one measured vehicle state per control period and
    returns the current's surge component u_c (m/s, along the body x axis):
    the surge speed through the water is ``state.u - u_c``.
    """

    def __init__(self, current_std: float, measurement_std: float):
        """
        Set the filter's gain.

        :param current_std: random-walk rate of each current component (m/s per sample).
        :param measurement_std: sensor noise of the sway velocity over ground (m/s).
        """
        if not (current_std > 0.0 and measurement_std > 0.0):
            raise ValueError(f'current_std and measurement_std must be positive, got '
                             f'{current_std}, {measurement_std}')
        # Steady state of P+ = P + q, K = P+ / (P+ + r): P+^2 - q P+ - q r = 0.
        q, r = current_std ** 2, measurement_std ** 2
        predicted = 0.5 * (q + math.sqrt(q * q + 4.0 * q * r))
        self.gain = predicted / (predicted + r)
        self.reset()

    def reset(self) -> None:
        """Forget the current (0 m/s); the next straight-flight sway is taken as it is."""
        self.north = self.east = 0.0
        self._gain = 1.0

    def update(self, state: VehicleState) -> float:
        """
        Correct the estimate with one measured state; return the surge current (m/s).

        A turn (|r| above :data:`STRAIGHT_YAW_RATE`), or a non-finite sway, yaw
        rate or heading, leaves the estimate as it is.
        """
        yaw = state.yaw
        if abs(state.r) <= STRAIGHT_YAW_RATE and math.isfinite(state.v) and math.isfinite(yaw):
            across_n, across_e = -math.sin(yaw), math.cos(yaw)  # starboard, in NED
            correction = self._gain * (state.v - across_n * self.north - across_e * self.east)
            self.north += correction * across_n
            self.east += correction * across_e
            self._gain = self.gain
        return self.surge(state)

    def surge(self, state: VehicleState) -> float:
        """Return the estimated current along the body x axis of ``state`` (m/s; 0 if unknown)."""
        yaw, pitch = state.yaw, state.pitch
        if not (math.isfinite(yaw) and math.isfinite(pitch)):
            return 0.0
        return math.cos(pitch) * (math.cos(yaw) * self.north + math.sin(yaw) * self.east)
