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
What identification works on: the axes' grey-box structures, the data, the results.

The structures are those of :mod:`auv_mpc_ros.core.greybox` (the paper's models
plus nuisance terms); a :class:`Segment` is the logged data of one axis at one
speed; :func:`~auv_mpc_ros.core.identification_fit.identify` fits them
(:mod:`auv_mpc_ros.core.identification_fit`) into :class:`AxisFit` results, and
:func:`speed_model_params` turns the speed fits into the speed controller's model.
"""

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Tuple

import numpy as np
from scipy.signal import savgol_filter

from .greybox import Structure, SUBSTEPS
from .models import LinearModel
from .vehicle import STATE_FIELDS


class IdentificationError(ValueError):
    """Data or an experiment that cannot give a model; the message says why."""


STRUCTURES: Dict[str, Structure] = {
    'speed': Structure(('u',), ('u',), ('m/s',), 'thrust', 'N', 'u',
                       ((0, 0),), (0,), (), (0,), measured_input=False),
    # Roll [p, phi] is simulated with the steering states: remus100 heels in a turn and the
    # heel enters the sway and yaw rows (the decoupled model drops it); fitted, then left out.
    'steering': Structure(('v', 'r', 'psi'), ('v', 'r', 'yaw'), ('m/s', 'rad/s', 'rad'),
                          'rudder', 'rad', 'psi',
                          ((0, 0), (0, 1), (0, 4), (1, 0), (1, 1), (1, 4),
                           (3, 0), (3, 1), (3, 3), (3, 4)), (0, 1, 3),
                          ((2, 1, 1.0, False), (4, 3, 1.0, False)), (0, 1, 3),
                          coupling=('v|v|', 'r|r|'), nuisance=('p', 'roll')),
    'depth': Structure(('w', 'q', 'z', 'theta'), ('w', 'q', 'down', 'pitch'),
                       ('m/s', 'rad/s', 'm', 'rad'), 'stern_plane', 'rad', 'z',
                       ((0, 0), (0, 1), (0, 3), (1, 0), (1, 1), (1, 3)), (0, 1),
                       ((2, 0, 1.0, False), (2, 3, -1.0, True), (3, 1, 1.0, False)), (0, 1),
                       coupling=('u', 'w|w|', 'q|q|')),
}
AXES = tuple(STRUCTURES)
#: Samples of the Savitzky-Golay smoothing of the states in the first pass's quadratic terms.
_SMOOTHING = 11


def never_moves(values: np.ndarray) -> bool:
    """Return whether a recorded signal is constant (spread at most 1e-12 of its unit)."""
    return float(np.ptp(values)) <= 1e-12


@dataclass(frozen=True)
class Segment:
    """
    Logged data of one axis at one operating speed, sampled every ``sample_time`` s.

    ``states`` is the measured state (rows in time, columns :data:`STATE_FIELDS`),
    ``commands`` the command of the axis' actuator held over each sample.
    ``actuator_path``, if measured (n x SUBSTEPS + 1), is the actuator position at the
    sub-instants of each sample (real time over ROS: a command changes somewhere inside
    a sample); without it the fit reconstructs the path from the fitted servo.
    """

    axis: str
    speed: float
    sample_time: float
    states: np.ndarray
    commands: np.ndarray
    actuator_path: Optional[np.ndarray] = None

    def __post_init__(self):
        if self.axis not in STRUCTURES:
            raise IdentificationError(f'unknown axis {self.axis!r}; expected one of {AXES}')
        if self.states.ndim != 2 or self.states.shape[1] != len(STATE_FIELDS) or \
                self.commands.shape != (self.states.shape[0],):
            raise IdentificationError('segment needs states (n x 15) and n commands')
        if self.actuator_path is not None and \
                self.actuator_path.shape != (self.states.shape[0], SUBSTEPS + 1):
            raise IdentificationError(f'segment needs an actuator path of n x {SUBSTEPS + 1}')
        paths = () if self.actuator_path is None else (('actuator path', self.actuator_path),)
        for name, values in (('state', self.states), ('command', self.commands)) + paths:
            bad = np.argwhere(~np.isfinite(values))
            if bad.size:
                raise IdentificationError(
                    f'{self.axis} data: non-finite {name} value at sample {bad[0][0]}')

    @property
    def still_nuisance(self) -> bool:
        """Return whether the axis' nuisance states never move (the paper's plant: no roll)."""
        return all(never_moves(self.states[:, STATE_FIELDS.index(name)])
                   for name in STRUCTURES[self.axis].nuisance)

    def model_data(self, structure: Optional[Structure] = None) -> np.ndarray:
        """Return the measured [model states, actuator position, couplings] columns."""
        structure = structure or STRUCTURES[self.axis]
        names = structure.fields + structure.nuisance + (structure.actuator,)
        columns = [self.states[:, STATE_FIELDS.index(name)] for name in names]
        for name in structure.coupling:
            values = self.states[:, STATE_FIELDS.index(name.split('|')[0])]
            if name.endswith('|'):  # quadratic damping of the smoothed measured state
                smooth = savgol_filter(values, _SMOOTHING, 2) if values.size > _SMOOTHING \
                    else values
                values = smooth * np.abs(smooth)
            columns.append(values)
        data = np.column_stack(columns)
        if 'yaw' in structure.fields:
            column = structure.fields.index('yaw')
            data[:, column] = np.unwrap(data[:, column])
        return data


@dataclass(frozen=True)
class FitSettings:
    """
    How to fit: window length (samples), held-out fraction and the warning threshold.

    :param passes: fits in sequence; each after the first takes the quadratic damping
        terms from the previous model's simulated states (noise-free, unlike the measured
        ones) and weights each state by the previous fit's residual.
    :param warn_relative_ci: warn when a model entry's 95 % half-width exceeds this
        fraction of its value (the data did not excite what it multiplies).
    :param prior_width: with a nominal model, the width of the prior about it, as a
        fraction of each row's typical rate (``identification_prior.Prior``).
    """

    window: int = 25
    holdout: float = 0.3
    min_windows: int = 4
    warn_relative_ci: float = 0.25
    passes: int = 3
    prior_width: float = 0.25

    def __post_init__(self):
        checks = (('window', self.window >= 2, 'at least 2 samples'),
                  ('holdout', 0.0 < self.holdout < 1.0, 'a fraction in (0, 1)'),
                  ('min_windows', self.min_windows >= 1, 'at least 1'),
                  ('warn_relative_ci', self.warn_relative_ci > 0.0, 'positive'),
                  ('passes', self.passes >= 1, 'at least 1'),
                  ('prior_width', 0.0 < self.prior_width < math.inf, 'positive and finite'))
        for name, good, need in checks:
            if not good:
                raise ValueError(f'fit settings: {name} must be {need}, got {getattr(self, name)}')


@dataclass(frozen=True)
class AxisFit:
    """
    An identified axis: the model, its parameters with 95 % intervals, fit and warnings.

    ``actuator_time_constant`` (s) and ``actuator_rate`` (slew limit, unit/s; inf for
    the thrust) are the fitted actuator's.
    """

    axis: str
    speed: float
    model: LinearModel
    actuator_time_constant: float
    actuator_rate: float
    parameters: Dict[str, float]
    intervals: Dict[str, float]
    fit: Dict[str, float]
    poles: np.ndarray
    zeros: np.ndarray
    warnings: Tuple[str, ...]
    held_out: Dict[str, np.ndarray]

    @property
    def output_fit(self) -> float:
        """Return the held-out fit (NRMSE %, 100 = perfect) of the axis output."""
        return self.fit[STRUCTURES[self.axis].output]

    @property
    def structure(self) -> Structure:
        """Return the structure fitted: the axis', without nuisance states that were still."""
        structure = STRUCTURES[self.axis]
        return structure if set(structure.parameter_names()) <= set(self.parameters) \
            else structure.without_nuisance()


def speed_model_params(fits: Mapping[float, AxisFit],
                       thrust_deduction: float) -> Mapping[str, float]:
    """
    Return the speed controller's model (mass, drag, damping, thrust lag) of speed fits.

    At each speed ``u' = a u + b T`` gives M = (1 - t_p) / b and the damping
    R = -a M; the drag coefficient C of the drag C u|u| is the least-squares fit of
    R = 2 C u over the speeds (the speed MPC takes its tangent at each scheduled
    speed), ``model.damping`` is R at the speed nearest 1.54 m/s and the thrust
    lag (the propeller's, or its shaft speed's) the mean fitted one.  t_p is not
    identifiable apart from M and keeps its params-file value.

    :param fits: the speed fits by operating speed (m/s).
    :raises IdentificationError: a non-positive thrust gain or no drag.
    """
    speeds = np.array(sorted(fits), dtype=float)
    masses, dampings = [], []
    for speed in speeds:
        a = float(fits[speed].model.A[0, 0])
        b = float(fits[speed].model.B[0, 0])
        if not b > 0.0:
            raise IdentificationError(
                f'speed fit at {speed:g} m/s has a non-positive thrust gain b = {b:.4g}')
        masses.append((1.0 - thrust_deduction) / b)
        dampings.append(-a * masses[-1])
    drag = float(np.dot(dampings, speeds) / (2.0 * np.dot(speeds, speeds)))
    if not drag > 0.0:
        raise IdentificationError(f'speed fits give no drag (C = {drag:.4g} N s^2/m^2)')
    nearest = int(np.argmin(np.abs(speeds - 1.54)))
    return {'model.mass': float(np.mean(masses)), 'model.drag_coefficient': drag,
            'model.damping': float(dampings[nearest]),
            'model.actuator_time_constant': float(np.mean(
                [fit.actuator_time_constant for fit in fits.values()]))}
