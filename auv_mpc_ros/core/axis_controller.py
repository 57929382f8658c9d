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
One autopilot axis: its controller designs wired to the vehicle state and one command.

What the axis reads from the full :class:`VehicleState` (the paper's model
states, the surge speed through the water, the pitch angle's rate), which of
its designs flies (by surge speed, acquiring or holding), its state filter and
current observer.  Built by :func:`auv_mpc_ros.core.autopilot.build_axis_controller`.
"""

from bisect import bisect
import math
from operator import attrgetter
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np

from .control_law import StepResult
from .controller import Controller
from .current import CurrentObserver
from .estimator import DisturbanceKalmanFilter
from .frames import wrap_angle
from .vehicle import VehicleState

#: Actuator command field of each axis, and the set point field it follows.
COMMAND_FIELDS = {'speed': 'thrust', 'steering': 'rudder', 'depth': 'stern_plane'}
SETPOINT_FIELDS = {'speed': 'speed', 'steering': 'heading', 'depth': 'depth'}

#: VehicleState field of each model state (the paper's names on the left).
VEHICLE_FIELDS = {'u': 'u', 'v': 'v', 'r': 'r', 'psi': 'yaw', 'w': 'w', 'q': 'q', 'z': 'down',
                  'theta': 'pitch', 'thrust': 'thrust', 'rudder': 'rudder',
                  'stern_plane': 'stern_plane'}


class CommandFilter:
    """
    First-order low-pass between the MPC and the actuator, inside the controller.

    The MPC's input v (held over a period Ts) drives f' = (v - f) / T; the filtered
    design's model carries this lag as its actuator state, so the MPC knows it.
    The command published for the coming period is the mean of f over it (the
    servo, ten times faster, follows it).
    """

    def __init__(self, time_constant: float, sample_time: float):
        """Make the filter: ``time_constant`` T (s), control period ``sample_time`` (s)."""
        if not (time_constant > 0.0 and sample_time > 0.0):
            raise ValueError(f'command filter needs a positive time constant, got '
                             f'{time_constant}')
        self.time_constant = time_constant
        # Over one period: f(k+1) = decay f(k) + (1 - decay) v, and the mean of f over
        # it is v + (f(k) - v) mean_weight.
        self.decay = math.exp(-sample_time / time_constant)
        self.mean_weight = time_constant / sample_time * (1.0 - self.decay)
        self.state: Optional[float] = None  # f at this instant (input unit)
        self.published: Optional[float] = None  # the command held over the last period

    def start(self, command: float) -> None:
        """Start at rest at ``command`` (input unit): a bumpless hand-over."""
        self.state = self.published = command

    def step(self, filter_input: float) -> float:
        """Advance one period with ``filter_input`` v; return the command to publish."""
        f = self.state
        self.published = filter_input + (f - filter_input) * self.mean_weight
        self.state = self.decay * f + (1.0 - self.decay) * filter_input
        return self.published


#: Control periods (10 s) of steady flight before the hold design takes over: the
#: arrival's transient is over (entered at once, the slower design let it overshoot).
HOLD_DWELL_PERIODS = 50


class AxisController:
    """
    One autopilot axis: a :class:`Controller` wired to the vehicle state and a command.

    With a speed schedule, the axis holds one controller per design speed and
    flies with the one designed nearest the surge speed through the water, handing
    the memory over when it switches (fin effectiveness grows with u^2, so one design
    cannot fly the whole speed range of a directionally unstable vehicle).
    With a current observer the surge speed is through the water (measured speed
    over ground minus the observed current): the speed set point and the model
    state u of the speed axis are the paper's u, the speed through the water.
    With a hold design the axis flies its own design through the manoeuvres and
    the hold design, with a heavier input-rate weight so that sensor noise moves
    the fin less, in steady flight: once the measured output error has stayed for
    :data:`HOLD_DWELL_PERIODS` within the hold band (out again beyond twice the
    band) or beyond the set-point governor's clip (a steady descent towards a far
    set point; out again at the clip, where the level-off begins).  With a filtered
    hold design, holding within the band (not in a descent) flies that design
    through a :class:`CommandFilter`: the sensor noise's sample-to-sample part is
    what makes the fin reverse, and the filter, modelled in that design, rolls it off.
    """

    def __init__(self, axis: str, controller: Controller,
                 setpoint_range: Tuple[float, float] = (-math.inf, math.inf),
                 schedule: Mapping[float, Controller] = None,
                 estimator: Optional[DisturbanceKalmanFilter] = None,
                 current_observer: Optional[CurrentObserver] = None,
                 hold: Optional[Tuple[float, Controller, Mapping[float, Controller]]] = None,
                 filtered_hold: Optional[Tuple[float, Controller,
                                               Mapping[float, Controller]]] = None):
        """
        Wrap ``controller`` for ``axis``.

        :param setpoint_range: accepted set points (output unit), for input validation.
        :param schedule: optional controllers by design surge speed (m/s); the axis
            starts with ``controller`` and switches to the nearest one each step.
        :param estimator: optional filter of the measured model state (on the
            model of ``controller``); the controller then acts on its estimate.
        :param current_observer: optional observer of the horizontal current; the
            surge speed (schedule, and the speed axis' state) is then through the water.
        :param hold: optional (band, controller, schedule) of the hold design: the
            output error band (output unit) and the controllers, as ``controller``
            and ``schedule``, flown while holding.
        :param filtered_hold: optional (time constant T (s), controller, schedule) of
            the filtered hold design, flown through a :class:`CommandFilter` while
            holding within the band; its model has the filter as its actuator lag
            (the same states as ``controller``'s, whose last is the actuator).
        """
        self.axis = axis
        self.command_field = COMMAND_FIELDS[axis]
        self.setpoint_field = SETPOINT_FIELDS[axis]
        self.controller = controller
        self.setpoint_range = setpoint_range
        self.schedule = dict(sorted((schedule or {}).items()))
        speeds = list(self.schedule)
        self._switch_speeds = [0.5 * (a + b) for a, b in zip(speeds, speeds[1:])]
        # The designs to pick from: (unscheduled, by speed) when acquiring / holding.
        self._designs = {False: (controller, list(self.schedule.values()))}
        self._hold_band = 0.0
        if hold is not None:
            band, hold_controller, hold_schedule = hold
            if not band > 0.0 or sorted(hold_schedule) != speeds:
                raise ValueError(f'hold design needs a positive band and the speeds {speeds}')
            self._hold_band = band
            self._designs[True] = (hold_controller,
                                   [hold_schedule[speed] for speed in speeds])
        self._filter = None
        if filtered_hold is not None:
            time_constant, filtered_controller, filtered_schedule = filtered_hold
            if hold is None or sorted(filtered_schedule) != speeds or \
                    filtered_controller.model.state_names != controller.model.state_names:
                raise ValueError('a filtered hold design needs a hold design, the speeds '
                                 f'{speeds} and the states {controller.model.state_names}')
            self._filter = CommandFilter(time_constant, controller.settings.sample_time)
            self._filtered_designs = (filtered_controller,
                                      [filtered_schedule[speed] for speed in speeds])
        self.holding = False
        self._inside = 0  # control periods the output error has been within the band
        self._regime = 0
        self.estimator = estimator
        self.current_observer = current_observer
        names = controller.model.state_names
        self._surge_index = names.index('u') if 'u' in names else None
        self._pitch_rate_index = names.index('q') if 'q' in names else None
        # Reads the model state and the actuator position in one call (a hot path).
        self._read = attrgetter(*(VEHICLE_FIELDS[name] for name in controller.model.state_names),
                                self.command_field)

    def model_state(self, state: VehicleState) -> np.ndarray:
        """
        Read the subsystem model state (model units) from the vehicle state.

        The depth model's q is the pitch angle's rate theta' = q cos(phi) - r sin(phi),
        as in its kinematics theta' = q: heeled in a turn, the body rate q carries
        r sin(phi) of the turn (0.008 rad/s at 2 deg of heel), and the roll
        oscillation of the turn made the stern plane chatter.  (The surge speed
        through the water is in :meth:`step`, which owns the current observer.)
        """
        return np.array(self._model_values(state, state.u)[0])

    def _model_values(self, state: VehicleState, surge: float) -> Tuple[Sequence[float], float]:
        """Return the model state (with ``surge`` for u) and the actuator position."""
        values = self._read(state)
        surge_index, pitch_rate_index = self._surge_index, self._pitch_rate_index
        if surge_index is None and pitch_rate_index is None:
            return values[:-1], values[-1]
        model_state = list(values[:-1])
        if surge_index is not None:
            model_state[surge_index] = surge
        roll = state.roll
        if pitch_rate_index is not None and roll != 0.0:
            model_state[pitch_rate_index] = (
                state.q * math.cos(roll) - state.r * math.sin(roll) if math.isfinite(roll)
                else math.nan)  # an unknown heel: an unknown pitch rate (input held)
        return model_state, values[-1]

    def step(self, state: VehicleState, setpoint: float,
             surge_current: Optional[float] = None) -> StepResult:
        """
        Command (input unit) for the coming control period from the measured state.

        :param surge_current: the current along the body x axis (m/s) that the
            current observer took from ``state`` already (an :class:`Autopilot`
            whose axes share one); None: this axis' observer (if any) takes it.
        """
        surge = state.u
        observer = self.current_observer
        if surge_current is not None:
            surge -= surge_current
        elif observer is not None:
            surge -= observer.update(state)
        model_state, applied = self._model_values(state, surge)
        holding = self.holding
        band = self._hold_band
        if band:
            controller = self.controller
            error = model_state[controller.output_index] - setpoint
            if controller.wrap_output:
                error = wrap_angle(error)
            error = abs(error)
            # Steady: holding the set point, or closing on it with the error clipped.
            regime = (1 if error < (2.0 * band if holding else band)
                      else -1 if error >= controller.settings.error_max else 0)
            self._inside = (self._inside + 1 if regime == self._regime else 1) if regime else 0
            self._regime = regime
            holding = self.holding = self._inside > HOLD_DWELL_PERIODS
        command_filter = self._filter
        filtered = command_filter is not None and holding and self._regime == 1
        unscheduled, scheduled = self._filtered_designs if filtered else self._designs[holding]
        nearest = self.controller
        if not scheduled:
            nearest = unscheduled
        elif math.isfinite(surge):
            nearest = scheduled[bisect(self._switch_speeds, abs(surge))]
        else:
            for _, other in self._all_designs():
                if other is not scheduled and nearest in other:  # another design's twin
                    nearest = scheduled[other.index(nearest)]
        if nearest is not self.controller:
            nearest.take_memory(self.controller, self._hand_over_filter(filtered))
            self.controller = nearest
        estimator = self.estimator
        if not filtered:
            if estimator is None or not all(map(math.isfinite, model_state)):
                return self.controller.step(model_state, setpoint, applied_input=applied)
            estimate = estimator.update(model_state, self.controller.previous_input)
            return self.controller.step(estimate, setpoint, applied_input=applied)
        # The filtered design's actuator state is the filter's; the state filter keeps
        # estimating the vehicle from the command the servo was given.
        if estimator is None or not all(map(math.isfinite, model_state)):
            estimate = np.array(model_state, dtype=float)
        else:
            estimate = np.array(estimator.update(model_state, command_filter.published))
        estimate[-1] = command_filter.state
        r = self.controller.step(estimate, setpoint, applied_input=command_filter.state)
        return StepResult(command_filter.step(r.input), r.status, r.active_constraints,
                          r.solve_time, r.slack, r.message, r.unreachable)

    @property
    def filtered_hold(self) -> Optional[Tuple[CommandFilter, Mapping[float, Controller]]]:
        """Return the command filter and the filtered hold design by speed (None: none)."""
        if self._filter is None:
            return None
        return self._filter, dict(zip(self.schedule, self._filtered_designs[1]))

    def _all_designs(self):
        """Yield (unscheduled, scheduled) of every design the axis has."""
        yield from self._designs.values()
        if self._filter is not None:
            yield self._filtered_designs

    def _hand_over_filter(self, filtered: bool) -> Optional[float]:
        """
        Return the previous input the next design starts from, None: the last one.

        Into the filtered design: the filter starts at rest at the command in force
        (v = f, bumpless).  Out of it: the next design continues from the command
        the servo was given.  Without a filtered design: None.
        """
        command_filter = self._filter
        if command_filter is None:
            return None
        unscheduled, scheduled = self._filtered_designs
        inside = self.controller is unscheduled or self.controller in scheduled
        if filtered and not inside:
            command_filter.start(self.controller.previous_input)
            return command_filter.state
        if not filtered and inside:
            return command_filter.published
        return None

    def reset(self, previous_input: Optional[float] = None) -> None:
        """Forget the memory; the next step starts bumpless from the actuator position."""
        self.controller.reset(previous_input)
        self.holding, self._inside, self._regime = False, 0, 0
        if self._filter is not None:  # forgotten too: the next design starts from reset's input
            self._filter.state = self._filter.published = None
        if self.estimator is not None:
            self.estimator.reset()
        if self.current_observer is not None:
            self.current_observer.reset()
