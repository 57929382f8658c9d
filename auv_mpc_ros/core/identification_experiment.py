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
Identification data: a closed-loop excitation experiment on a plant, or a recorded CSV.

Experiment: the autopilot holds the operating point (speed, depth, heading) and a
bounded PRBS (a maximum-length sequence, :func:`scipy.signal.max_len_seq`, each
bit held a few control periods) is added to one command at a time, axis by axis
(closed loop, so the open-loop unstable depth and steering dynamics stay
bounded).  The vehicle must stay inside an :class:`Envelope`; leaving it (or the
plant diverging) aborts the experiment with an :class:`IdentificationError`.
"""

from dataclasses import dataclass, field, replace
import math
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from scipy.signal import max_len_seq

from .autopilot import Autopilot, AXES, COMMAND_FIELDS, node_name, SETPOINT_FIELDS
from .identification import IdentificationError, Segment, STRUCTURES
from .plant_base import PlantDivergedError
from .plants import initial_state
from .vehicle import Commands, Plant, Setpoints, STATE_FIELDS


@dataclass(frozen=True)
class Excitation:
    """
    The dither of each axis: PRBS amplitude (command unit), bit length and durations.

    :param amplitude: +/- dither added to the autopilot's command (N, rad).
    :param hold: control periods each PRBS bit is held (longer for slower axes).
    :param setpoint_amplitude: +/- slow PRBS on the axis' set point around the
        operating point (m/s, rad, m): the large, slow motion that lifts the
        states above the sensor noise (the command dither adds the fast part).
    :param setpoint_hold: control periods each set-point bit is held.
    :param duration: seconds of dithered flight per axis and speed.
    :param settle: seconds of undithered flight first (the autopilot settles).
    """

    amplitude: Mapping[str, float] = field(default_factory=lambda: {
        'speed': 1.5, 'steering': 0.06, 'depth': 0.03})
    hold: Mapping[str, int] = field(default_factory=lambda: {
        'speed': 15, 'steering': 5, 'depth': 5})
    setpoint_amplitude: Mapping[str, float] = field(default_factory=lambda: {
        'speed': 0.1, 'steering': 0.08, 'depth': 0.15})
    setpoint_hold: Mapping[str, int] = field(default_factory=lambda: {
        'speed': 100, 'steering': 50, 'depth': 75})
    duration: float = 200.0
    settle: float = 20.0
    seed: int = 0

    def __post_init__(self):
        for axis in AXES:
            if not (self.amplitude.get(axis, 0.0) > 0.0 and self.hold.get(axis, 0) >= 1):
                raise ValueError(f'excitation of {axis}: need amplitude > 0 and hold >= 1')
        if not (self.duration > 0.0 and self.settle >= 0.0):
            raise ValueError('excitation: need duration > 0 and settle >= 0')

    def sequence(self, axis: str, n_samples: int, setpoint: bool = False) -> np.ndarray:
        """Return ``n_samples`` values (+/- amplitude) of the command (or set-point) PRBS."""
        hold = (self.setpoint_hold if setpoint else self.hold)[axis]
        bits = max(4, math.ceil(math.log2(n_samples / hold + 1)))
        sequence = max_len_seq(bits)[0].astype(float) * 2.0 - 1.0
        rng = np.random.default_rng([self.seed, AXES.index(axis), int(setpoint)])
        sequence = np.repeat(np.roll(sequence, rng.integers(sequence.size)), hold)
        amplitude = (self.setpoint_amplitude if setpoint else self.amplitude)[axis]
        return amplitude * sequence[:n_samples]


@dataclass(frozen=True)
class Envelope:
    """Where the experiment may fly: |pitch| (rad), depth, heading and speed bands."""

    pitch_max: float = math.radians(20.0)
    depth_band: float = 10.0
    heading_band: float = math.radians(90.0)
    speed_band: float = 0.6

    def violation(self, state, setpoints: Setpoints) -> str:
        """Return why ``state`` is outside the envelope around ``setpoints`` ('' inside)."""
        heading_error = math.remainder(state.yaw - setpoints.heading, 2.0 * math.pi)
        checks = (
            (abs(state.pitch) > self.pitch_max,
             f'pitch {math.degrees(state.pitch):.1f} deg outside +/- '
             f'{math.degrees(self.pitch_max):.1f} deg'),
            (abs(state.down - setpoints.depth) > self.depth_band,
             f'depth {state.down:.2f} m outside {setpoints.depth:g} +/- {self.depth_band:g} m'),
            (abs(heading_error) > self.heading_band,
             f'heading {math.degrees(heading_error):.1f} deg off the operating heading'),
            (abs(state.u - setpoints.speed) > self.speed_band,
             f'speed {state.u:.2f} m/s outside {setpoints.speed:g} +/- {self.speed_band:g}'),
            (not state.is_finite(), 'non-finite state'),
        )
        return next((why for bad, why in checks if bad), '')


@dataclass(frozen=True)
class Phase:
    """
    One (speed, axis) of the experiment, by control instant.

    ``dither`` is added to the axis' command and ``moves`` to its set point at
    each instant; the first ``settle`` instants are flown undithered, not recorded.
    """

    speed: float
    axis: str
    dither: np.ndarray
    moves: np.ndarray
    settle: int

    @property
    def instants(self) -> int:
        """Return the number of control instants of the phase (settle and record)."""
        return self.dither.size

    def setpoints(self, operating: Setpoints, k: int) -> Setpoints:
        """Return the set points of instant ``k``: the operating point, the axis' moved."""
        name = SETPOINT_FIELDS[self.axis]
        operating = replace(operating, speed=self.speed)
        return replace(operating, **{name: getattr(operating, name) + self.moves[k]})

    def command(self, autopilot_command: float, k: int, limits: Tuple[float, float]) -> float:
        """Return the command sent at instant ``k``: the autopilot's plus the dither, clipped."""
        return min(max(autopilot_command + self.dither[k], limits[0]), limits[1])


#: Controller parameters the experiment flies with, whatever the params file says: one
#: design throughout.  The hold design (a heavy input-rate weight within a band of the
#: set point, H8's ride quality) switches the loop with the set-point PRBS inside its band,
#: and took the noise-free depth damping 4.4 % -> 8.6 % off.
EXPERIMENT_CONTROLLER_PARAMS = {'mpc.hold.input_rate_weight': 0.0}


def experiment_controllers(params_by_node: Mapping[str, Mapping]) -> Dict[str, Dict]:
    """Return a copy of the params with the controllers set up for the experiment."""
    params = {node: dict(values) for node, values in params_by_node.items()}
    for axis in AXES:
        params[node_name(axis)].update(
            (name, value) for name, value in EXPERIMENT_CONTROLLER_PARAMS.items()
            if name in params[node_name(axis)])
    return params


def command_limits(matched: Mapping[str, Mapping]) -> Dict[str, Tuple[float, float]]:
    """Return each axis' (low, high) command limits (N, rad) of the matched params."""
    return {axis: (matched[node_name(axis)]['limits.input_min'],
                   matched[node_name(axis)]['limits.input_max']) for axis in AXES}


def experiment_phases(speeds: Sequence[float], axes: Sequence[str], excitation: Excitation,
                      period: float) -> List[Phase]:
    """Return the phases of the experiment: each speed, each axis, at ``period`` s."""
    n_settle = round(excitation.settle / period)
    n_run = round(excitation.duration / period)
    settle = np.zeros(n_settle)
    return [Phase(float(speed), axis,
                  np.concatenate([settle, excitation.sequence(axis, n_run)]),
                  np.concatenate([settle, excitation.sequence(axis, n_run, setpoint=True)]),
                  n_settle)
            for speed in speeds for axis in axes]


def run_experiment(plant: Plant, autopilot: Autopilot, speeds: Sequence[float],
                   axes: Sequence[str] = AXES,
                   command_limits: Mapping[str, Tuple[float, float]] = None,
                   excitation: Excitation = Excitation(), envelope: Envelope = Envelope(),
                   depth: float = 30.0, heading: float = 0.0) -> List[Segment]:
    """
    Fly the excitation experiment; return one :class:`Segment` per (speed, axis).

    Each phase starts from the plant trimmed at the operating point.

    :param command_limits: (low, high) per axis that dithered commands are clipped to
        (default: no clipping; the actuators saturate anyway).
    :raises IdentificationError: the vehicle left the envelope or the plant diverged.
    """
    period = autopilot.control_period
    segments = []
    for phase in experiment_phases(speeds, axes, excitation, period):
        operating = Setpoints(speed=phase.speed, heading=heading, depth=depth)
        limits = (command_limits or {}).get(phase.axis, (-math.inf, math.inf))
        name = COMMAND_FIELDS[phase.axis]
        recording = Recording(phase, period)
        plant.reset(initial_state({'initial.speed': phase.speed, 'initial.depth': depth,
                                   'initial.heading': heading}, plant))
        autopilot.reset()
        for k in range(phase.instants):
            measured = plant.measure()
            why = envelope.violation(plant.state, operating)
            if why:
                raise IdentificationError(
                    f'experiment aborted ({phase.axis} at {phase.speed:g} m/s, '
                    f't = {k * period:.1f} s): {why}')
            command, _ = autopilot.step(measured, phase.setpoints(operating, k))
            value = phase.command(getattr(command, name), k, limits)
            recording.add(k, measured, value)
            try:
                plant.step(Commands(**{**vars(command), name: value}), period)
            except PlantDivergedError as error:
                raise IdentificationError(f'experiment aborted: {error}') from None
        segments.append(recording.segment())
    return segments


class Recording:
    """The recorded instants of one phase: measured states and the commands sent."""

    def __init__(self, phase: Phase, period: float):
        """Make room for the phase's recorded instants (after its settling)."""
        self.phase, self.period = phase, period
        count = phase.instants - phase.settle
        self.states = np.full((count, len(STATE_FIELDS)), np.nan)
        self.commands = np.full(count, np.nan)
        self.actuator_path: Optional[np.ndarray] = None

    def add(self, k: int, measured, command: float, path: Optional[np.ndarray] = None) -> None:
        """Record instant ``k`` of the phase (settling instants are not kept), its fin path."""
        if k >= self.phase.settle:
            self.states[k - self.phase.settle] = measured.to_array()
            self.commands[k - self.phase.settle] = command
            if path is not None:
                if self.actuator_path is None:
                    self.actuator_path = np.full((self.commands.size, path.size), np.nan)
                self.actuator_path[k - self.phase.settle] = path

    def segment(self, length: Optional[int] = None) -> Segment:
        """Return the phase's :class:`Segment` of the first ``length`` recorded instants."""
        path = None if self.actuator_path is None else self.actuator_path[:length]
        return Segment(self.phase.axis, self.phase.speed, self.period, self.states[:length],
                       self.commands[:length], path)


def required_columns(axes: Sequence[str] = AXES) -> List[str]:
    """Return the CSV columns :func:`segments_from_csv` needs for ``axes``."""
    columns = []
    for axis in axes:
        structure = STRUCTURES[axis]
        names = structure.fields + structure.nuisance + (structure.actuator,) + tuple(
            name.split('|')[0] for name in structure.coupling)
        columns += [f'measured_{name}' for name in names]
        columns.append(f'command_{COMMAND_FIELDS[axis]}')
    return ['time', 'measured_u'] + [c for c in dict.fromkeys(columns) if c != 'measured_u']


def segments_from_csv(path: Path, axes: Sequence[str] = AXES,
                      command_limits: Optional[Mapping[str, Tuple[float, float]]] = None
                      ) -> List[Segment]:
    """
    Read a recorded run (``trajectory.csv`` of auv_mpc_sim, or any CSV with the columns).

    Needs ``time`` (s, uniform steps), ``measured_<field>`` of every state the
    axes use and ``command_<thrust|rudder|stern_plane>``; the operating speed is
    the mean measured surge speed.  IdentificationError naming what is missing.

    :param command_limits: (low, high) per axis the actuators saturate at: a recorded
        command beyond them is what the actuator was asked for, not where it went.
    """
    try:
        with open(path) as stream:
            header = stream.readline().strip().split(',')
        table = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    except (OSError, ValueError) as error:
        raise IdentificationError(f'{path}: cannot read: {error}') from None
    missing = [c for c in required_columns(axes) if c not in header]
    if missing:
        raise IdentificationError(f'{path}: missing column(s) {", ".join(missing)}')
    if table.shape[1] != len(header):
        raise IdentificationError(f'{path}: {table.shape[1]} values per row, '
                                  f'{len(header)} column names')
    columns: Dict[str, np.ndarray] = {name: table[:, i] for i, name in enumerate(header)}
    time = columns['time']
    steps = np.diff(time)
    if time.size < 3 or not np.all(np.isfinite(time)):
        raise IdentificationError(f'{path}: too few rows or a non-finite time')
    sample_time = float(np.median(steps))
    if not (sample_time > 0.0 and np.allclose(steps, sample_time, rtol=1e-6, atol=1e-9)):
        raise IdentificationError(f'{path}: time must advance in uniform steps')
    states = np.zeros((time.size, len(STATE_FIELDS)))
    for i, name in enumerate(STATE_FIELDS):
        if f'measured_{name}' in columns:
            states[:, i] = columns[f'measured_{name}']
    speed = float(np.nanmean(columns['measured_u']))
    limits = command_limits or {}
    return [Segment(axis, speed, sample_time, states,
                    np.clip(columns[f'command_{COMMAND_FIELDS[axis]}'],
                            *limits.get(axis, (-math.inf, math.inf))))
            for axis in axes]
