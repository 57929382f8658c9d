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
Grey-box identification of the three decoupled MPC models from a vehicle's own motion.

The structures are those of :mod:`auv_mpc_ros.core.greybox` (the paper's models
plus nuisance terms).  The data are cut into windows; the parameters minimise, by
:func:`scipy.optimize.least_squares`, the simulation error over every window,
each from its best initial state (variable projection: the open-loop unstable
depth and steering models are never simulated far, and a noisy first sample
does not bias them).  The initial guess is the equation-error fit of smoothed
rates.  Parameter intervals (95 %) come from the Jacobian at the optimum; the
fit (NRMSE) is measured the same way on a held-out tail of each record.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Mapping, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import savgol_filter, ss2zpk

from .greybox import (fit_actuator, initial_guess, predict, reconstruct_inputs, sampled,
                      Structure, thrust_lag)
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
#: Least command spread of the held-out part, as a fraction of that of the fitted part.
_HELD_OUT_EXCITATION = 0.2


@dataclass(frozen=True)
class Segment:
    """
    Logged data of one axis at one operating speed, sampled every ``sample_time`` s.

    ``states`` is the measured state (rows in time, columns :data:`STATE_FIELDS`),
    ``commands`` the command of the axis' actuator held over each sample.
    """

    axis: str
    speed: float
    sample_time: float
    states: np.ndarray
    commands: np.ndarray

    def __post_init__(self):
        if self.axis not in STRUCTURES:
            raise IdentificationError(f'unknown axis {self.axis!r}; expected one of {AXES}')
        if self.states.ndim != 2 or self.states.shape[1] != len(STATE_FIELDS) or \
                self.commands.shape != (self.states.shape[0],):
            raise IdentificationError('segment needs states (n x 15) and n commands')
        for name, values in (('state', self.states), ('command', self.commands)):
            bad = np.argwhere(~np.isfinite(values))
            if bad.size:
                raise IdentificationError(
                    f'{self.axis} data: non-finite {name} value at sample {bad[0][0]}')

    def model_data(self) -> np.ndarray:
        """Return the measured [model states, actuator position, couplings] columns."""
        structure = STRUCTURES[self.axis]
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
    """

    window: int = 25
    holdout: float = 0.3
    min_windows: int = 4
    warn_relative_ci: float = 0.25
    passes: int = 3


@dataclass(frozen=True)
class AxisFit:
    """An identified axis: the model, its parameters with 95 % intervals, fit and warnings."""

    axis: str
    speed: float
    model: LinearModel
    actuator_time_constant: float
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


@dataclass(frozen=True)
class _Windows:
    """The windows of one record: measured states, inputs and start indices."""

    measured: np.ndarray
    inputs: np.ndarray

    @classmethod
    def cut(cls, structure: Structure, data: np.ndarray, inputs: np.ndarray,
            window: int) -> '_Windows':
        starts = np.arange(0, data.shape[0] - window, window)
        states = data[:, :structure.simulated]
        index = starts[:, None] + np.arange(window + 1)[None, :]
        return cls(states[index], inputs[starts[:, None] + np.arange(window)[None, :]])

    @property
    def count(self) -> int:
        return self.measured.shape[0]


def _predict_all(structure: Structure, theta: np.ndarray, speed: float, sample_time: float,
                 windows: Sequence[_Windows], scale: np.ndarray) -> List[np.ndarray]:
    phi, gains = sampled(structure, theta, speed, sample_time)
    return [predict(phi, gains, w.measured, w.inputs, scale) for w in windows]


def _noise_levels(states: np.ndarray) -> np.ndarray:
    """
    Return the first weights of the states: their sensor-noise std as the data show it.

    White noise of std s gives second differences of std sqrt(6) s, which the slow
    motion hardly adds to at 5 Hz; floored at 1 % of each state's spread (noise-free
    data).  Weighting by the spread instead lets a state that is mostly noise (w)
    outweigh those that carry the motion (z, theta) and steer the fit astray.
    """
    rough = np.std(np.diff(states, 2, axis=0), axis=0) / math.sqrt(6.0)
    return np.maximum(rough, np.maximum(1e-2 * states.std(axis=0), 1e-12))


def _simulated_couplings(structure: Structure, theta: np.ndarray, speed: float,
                         sample_time: float, data: np.ndarray, inputs: np.ndarray, window: int,
                         scale: np.ndarray) -> np.ndarray:
    """
    Return ``data`` with each quadratic coupling (``r|r|``) of the model's simulated state.

    The simulation is that of the fit: windows from their best initial states
    (the last one ends with the record).
    """
    windows = _Windows.cut(structure, data, inputs, window)
    predicted = _predict_all(structure, theta, speed, sample_time, [windows], scale)[0]
    simulated = data[:, :structure.simulated].copy()
    covered = windows.count * window
    simulated[:covered] = predicted[:, :-1].reshape(-1, structure.simulated)
    tail = _Windows.cut(structure, data[-window - 1:], inputs[-window:], window)
    simulated[-window - 1:] = _predict_all(structure, theta, speed, sample_time, [tail],
                                           scale)[0][0]
    data = data.copy()
    names = structure.fields + structure.nuisance
    for c, name in enumerate(structure.coupling):
        base = name.split('|')[0]
        if name.endswith('|') and base in names:
            values = simulated[:, names.index(base)]
            data[:, structure.n + 1 + c] = values * np.abs(values)
    return data


def fit_axis(segments: Sequence[Segment], settings: FitSettings = FitSettings()) -> AxisFit:
    """
    Fit the structure of the segments' axis (one operating speed) to their data.

    :param segments: one or more segments of one axis at (about) one speed.
    :raises IdentificationError: too short, constant (no excitation) or unusable data.
    """
    axis = segments[0].axis
    structure = STRUCTURES[axis]
    speed = float(np.mean([s.speed for s in segments]))
    sample_time = segments[0].sample_time
    window = settings.window
    records = []
    for segment in segments:
        data = segment.model_data()
        split = int(round(data.shape[0] * (1.0 - settings.holdout)))
        need = window * settings.min_windows + 1
        if split < need or data.shape[0] - split < window + 1:
            raise IdentificationError(
                f'{axis} data too short: {data.shape[0]} samples '
                f'({data.shape[0] * sample_time:g} s); need at least '
                f'{math.ceil(need / (1.0 - settings.holdout)) + window} samples '
                f'({settings.min_windows} windows of {window} to fit, one held out)')
        held, fitted = np.ptp(segment.commands[split:]), np.ptp(segment.commands[:split])
        if not held > _HELD_OUT_EXCITATION * fitted:
            raise IdentificationError(
                f'no excitation in the held-out {axis} data: the {structure.actuator} command '
                f'moves {held:.2g} in the last {settings.holdout:.0%} of the record, '
                f'{fitted:.2g} before; excite the whole record (auv_mpc_identify without --csv '
                'flies an experiment)')
        records.append((data, segment.commands, split))
    fit_data = np.vstack([data[:split + 1] for data, _, split in records])
    fit_commands = np.concatenate([commands[:split + 1] for _, commands, split in records])
    _check_excitation(axis, structure, fit_data, fit_commands)
    n = structure.n
    if structure.measured_input:
        servo = fit_actuator(fit_data[:, n], fit_commands, sample_time)
        tau = servo[0]
    else:
        servo = None
        tau = min(max(thrust_lag(fit_data[:, n], fit_commands, sample_time), 2e-3), 10.0)
    guess = initial_guess(structure, fit_data, sample_time, tau)
    # A measured fin position drives the fin models: the servo lag is fitted apart.
    free = guess[:-1] if structure.measured_input else guess

    def full(vector: np.ndarray) -> np.ndarray:
        return np.append(vector, tau) if structure.measured_input else vector

    lower = np.full(free.size, -np.inf)
    upper = np.full(free.size, np.inf)
    if not structure.measured_input:
        lower[-1], upper[-1] = 1e-3, 20.0
    scale = _noise_levels(fit_data[:, :structure.simulated])
    theta = None
    for _ in range(settings.passes):
        fit_windows, held_windows = [], []
        for data, commands, split in records:
            if theta is not None:
                data = _simulated_couplings(structure, theta, speed, sample_time, data,
                                            reconstruct_inputs(structure, data, commands, servo,
                                                               sample_time), window, scale)
            inputs = reconstruct_inputs(structure, data, commands, servo, sample_time)
            fit_windows.append(_Windows.cut(structure, data[:split + 1], inputs[:split],
                                            window))
            held_windows.append(_Windows.cut(structure, data[split:], inputs[split:], window))

        def residuals(vector: np.ndarray) -> np.ndarray:
            predicted = _predict_all(structure, full(vector), speed, sample_time, fit_windows,
                                     scale)
            return np.concatenate([((p - w.measured) / scale).ravel()
                                   for p, w in zip(predicted, fit_windows)])

        with np.errstate(over='ignore', invalid='ignore'):
            result = least_squares(residuals, free, bounds=(lower, upper), x_scale='jac')
        if not (result.status > 0 and np.all(np.isfinite(result.x))):
            raise IdentificationError(f'{axis} fit did not converge: {result.message}')
        free = result.x
        theta = full(free)
        # Maximum likelihood for independent sensor noise of unknown levels: weight each
        # state by its residual, not by its spread (a noisy w no longer outweighs theta).
        rms = np.sqrt(np.mean(residuals(free).reshape(-1, structure.simulated) ** 2, axis=0))
        scale = np.maximum(scale * rms, 1e-12)
    names = structure.parameter_names()
    intervals = _intervals(result, names[:free.size])
    intervals.setdefault('tau', math.nan)
    warnings = tuple(
        f'{axis}: {name} = {theta[k]:.4g} +/- {intervals[name]:.2g} (95 %) is poorly '
        'determined: the data hardly excite what it multiplies'
        for k, name in enumerate(names[:structure.model_parameters])
        if structure.in_model(name)
        and intervals[name] > settings.warn_relative_ci * abs(theta[k]))
    A, B, _, _, tau = structure.matrices(theta, speed)
    size = structure.size
    model = LinearModel(
        A=A[:size, :size], B=B[:size].reshape(-1, 1),
        C=[[1.0 if s == structure.output else 0.0 for s in structure.states]],
        state_names=structure.states, input_name=structure.actuator,
        output_name=structure.output, state_units=structure.units,
        input_unit=structure.input_unit,
        description=f'{axis} identified at {speed:.3g} m/s')
    fit, held = _held_out_fit(structure, theta, speed, sample_time, held_windows, scale)
    zeros, poles, _ = ss2zpk(model.A, model.B, model.C, np.zeros((1, 1)))
    return AxisFit(axis=axis, speed=speed, model=model, actuator_time_constant=float(tau),
                   parameters=dict(zip(names, theta.tolist())), intervals=intervals, fit=fit,
                   poles=np.sort_complex(poles), zeros=np.sort_complex(zeros),
                   warnings=warnings, held_out=held)


def _check_excitation(axis: str, structure: Structure, data: np.ndarray,
                      commands: np.ndarray) -> None:
    if float(np.ptp(commands)) <= 1e-9 * max(1.0, float(np.abs(commands).max())):
        raise IdentificationError(
            f'no excitation: the {structure.actuator} command is constant in the {axis} data')
    for k in structure.dynamic_rows:
        if float(np.ptp(data[:, k])) <= 1e-12:
            raise IdentificationError(
                f'no excitation: {structure.simulated_names[k]} is constant in the {axis} data')


def _intervals(result, names: Sequence[str]) -> Dict[str, float]:
    """95 % half-widths from the Jacobian at the optimum (Gaussian approximation)."""
    jacobian = result.jac
    dof = max(jacobian.shape[0] - jacobian.shape[1], 1)
    variance = 2.0 * result.cost / dof
    covariance = np.linalg.pinv(jacobian.T @ jacobian) * variance
    half = 1.96 * np.sqrt(np.maximum(np.diag(covariance), 0.0))
    return dict(zip(names, half.tolist()))


def nrmse_fit(measured: np.ndarray, predicted: np.ndarray) -> float:
    """Return the fit 100 (1 - |y - y_hat| / |y - mean y|) in % (100 = perfect)."""
    spread = np.linalg.norm(measured - measured.mean())
    if spread == 0.0:
        return math.nan
    return float(100.0 * (1.0 - np.linalg.norm(measured - predicted) / spread))


def _held_out_fit(structure: Structure, theta: np.ndarray, speed: float, sample_time: float,
                  windows: Sequence[_Windows], scale: np.ndarray):
    width = structure.simulated
    measured = np.vstack([w.measured.reshape(-1, width) for w in windows])
    predicted = np.vstack([p.reshape(-1, width) for p in _predict_all(
        structure, theta, speed, sample_time, windows, scale)])
    names = structure.simulated_names
    fit = {name: nrmse_fit(measured[:, k], predicted[:, k]) for k, name in enumerate(names)}
    time = np.arange(measured.shape[0]) * sample_time
    return fit, {'time': time, 'measured': measured, 'predicted': predicted,
                 'window': windows[0].measured.shape[1]}


def identify(segments: Sequence[Segment],
             settings: FitSettings = FitSettings()) -> Dict[str, Dict[float, AxisFit]]:
    """
    Fit every axis at every operating speed found in ``segments``.

    Segments of one axis whose speeds differ by less than 0.05 m/s are fitted
    together.  Returns ``{axis: {speed: AxisFit}}``, speeds rounded to mm/s.
    """
    if not segments:
        raise IdentificationError('no data to identify from')
    groups: Dict[Tuple[str, float], List[Segment]] = {}
    for segment in segments:
        key = next((k for k in groups if k[0] == segment.axis
                    and abs(k[1] - segment.speed) < 0.05), (segment.axis, segment.speed))
        groups.setdefault(key, []).append(segment)
    fits: Dict[str, Dict[float, AxisFit]] = {}
    for (axis, _), members in groups.items():
        result = fit_axis(members, settings)
        fits.setdefault(axis, {})[round(result.speed, 3)] = result
    return {axis: dict(sorted(fits[axis].items())) for axis in AXES if axis in fits}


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
