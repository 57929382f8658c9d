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
The output-error fit of one axis: windows, passes, intervals and the held-out fit.

The parameters of the axis' :class:`~auv_mpc_ros.core.greybox.Structure`
minimise, by :func:`scipy.optimize.least_squares`, the simulation error over
every window of the data, each window from its best initial state (variable
projection: the open-loop unstable depth and steering models are never
simulated far, and a noisy first sample does not bias them).  The initial guess
is the equation-error fit of smoothed rates; a nominal model (the params file's)
is one more start and the prior (:mod:`~auv_mpc_ros.core.identification_prior`).
Parameter intervals (95 %) come from the Jacobian at the optimum; the fit (NRMSE)
is measured the same way on a held-out tail of each record.
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import ss2zpk

from .greybox import (fit_actuator, GUESS_SMOOTHING, initial_guess, predict,
                      reconstruct_inputs, sampled, Structure, substep_states, thrust_lag)
from .identification import (AXES, AxisFit, FitSettings, IdentificationError,
                             never_moves, Segment, STRUCTURES)
from .identification_prior import Prior, with_model
from .models import LinearModel

#: Least command spread of the held-out part, as a fraction of that of the fitted part.
_HELD_OUT_EXCITATION = 0.2
#: Iterations from each initial guess before the best one is fitted to the end.
_START_ITERATIONS = 10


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
    Return ``inputs`` with each quadratic coupling (``r|r|``) of the model's simulated state.

    The simulation is that of the fit: windows from their best initial states (the
    last one ends with the record), then within each sample over its sub-steps, each
    sub-step's term the mean of those at its ends.  Interpolated between the samples
    instead, the pitch damping ``q|q|`` (half the linear damping at 0.01 rad/s on
    remus100, and the fin moves the rate that much within a sample) took the
    noise-free depth A[2,2] 8-10 % off on three excitation seeds of four.
    """
    if not any(name.endswith('|') for name in structure.coupling):
        return inputs  # no quadratic term (speed): nothing to simulate
    windows = _Windows.cut(structure, data, inputs, window)
    predicted = _predict_all(structure, theta, speed, sample_time, [windows], scale)[0]
    simulated = data[:, :structure.simulated].copy()
    covered = windows.count * window
    simulated[:covered] = predicted[:, :-1].reshape(-1, structure.simulated)
    tail = _Windows.cut(structure, data[-window - 1:], inputs[-window:], window)
    simulated[-window - 1:] = _predict_all(structure, theta, speed, sample_time, [tail],
                                           scale)[0][0]
    path = substep_states(structure, theta, speed, sample_time, simulated, inputs)
    inputs = inputs.copy()
    names = structure.fields + structure.nuisance
    for c, name in enumerate(structure.coupling):
        base = name.split('|')[0]
        if name.endswith('|') and base in names:
            values = path[:, :, names.index(base)]
            values = values * np.abs(values)
            inputs[:, :, 1 + c] = 0.5 * (values[:, 1:] + values[:, :-1])
    return inputs


def operating_speed(segments: Sequence[Segment]) -> float:
    """Return the operating speed (m/s) of segments fitted together: their mean."""
    return float(np.mean([segment.speed for segment in segments]))


def fit_axis(segments: Sequence[Segment], settings: FitSettings = FitSettings(),
             nominal: Optional[LinearModel] = None) -> AxisFit:
    """
    Fit the structure of the segments' axis (one operating speed) to their data.

    :param segments: one or more segments of one axis at (about) one speed.
    :param nominal: the axis' model as the params file flies it at this speed: one more
        start of the fit and the prior about it (:class:`Prior`).
    :raises IdentificationError: too short, constant (no excitation) or unusable data.
    """
    axis = segments[0].axis
    structure = STRUCTURES[axis]
    if structure.nuisance and all(segment.still_nuisance for segment in segments):
        structure = structure.without_nuisance()
    speed = operating_speed(segments)
    sample_time = segments[0].sample_time
    window = settings.window
    records = []
    for segment in segments:
        data = segment.model_data(structure)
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
        records.append((data, segment.commands, split, segment.actuator_path))
    fit_data = np.vstack([data[:split + 1] for data, _, split, _ in records])
    fit_commands = np.concatenate([commands[:split + 1] for _, commands, split, _ in records])
    _check_excitation(axis, structure, fit_data, fit_commands)
    n = structure.n
    if structure.measured_input:
        servo = fit_actuator(fit_data[:, n], fit_commands, sample_time)
        tau = servo[0]
    else:
        servo = None
        tau = min(max(thrust_lag(fit_data[:, n], fit_commands, sample_time), 2e-3), 10.0)
    # Several equation-error guesses (smoothing lengths): a windowed fit started from a
    # poor one can settle on a mirrored fast mode (an unstable pole for a stable one)
    # that the windows' initial states hide; the first pass keeps the best of them.
    # A measured fin position drives the fin models: the servo lag is fitted apart.
    starts = [guess[:-1] if structure.measured_input else guess
              for guess in (initial_guess(structure, fit_data, sample_time, tau, length)
                            for length in GUESS_SMOOTHING)]
    if nominal is not None:
        starts.append(with_model(structure, starts[0], nominal))
    free = starts[0]

    def full(vector: np.ndarray) -> np.ndarray:
        return np.append(vector, tau) if structure.measured_input else vector

    lower = np.full(free.size, -np.inf)
    upper = np.full(free.size, np.inf)
    if not structure.measured_input:
        lower[-1], upper[-1] = 1e-3, 20.0
    prior = None if nominal is None else \
        Prior.about(structure, nominal, fit_data, settings.prior_width)
    scale = _noise_levels(fit_data[:, :structure.simulated])
    # The fin path (or the held thrust command) is the same in every pass.
    measured_inputs = [reconstruct_inputs(structure, data, commands, servo, sample_time, path)
                       for data, commands, _, path in records]
    theta = None
    for _ in range(settings.passes):
        fit_windows, held_windows = [], []
        for (data, _, split, _), inputs in zip(records, measured_inputs):
            if theta is not None:
                inputs = _simulated_couplings(structure, theta, speed, sample_time, data,
                                              inputs, window, scale)
            fit_windows.append(_Windows.cut(structure, data[:split + 1], inputs[:split],
                                            window))
            held_windows.append(_Windows.cut(structure, data[split:], inputs[split:], window))

        def data_residuals(vector: np.ndarray) -> np.ndarray:
            predicted = _predict_all(structure, full(vector), speed, sample_time, fit_windows,
                                     scale)
            return np.concatenate([((p - w.measured) / scale).ravel()
                                   for p, w in zip(predicted, fit_windows)])

        def residuals(vector: np.ndarray) -> np.ndarray:
            errors = data_residuals(vector)
            return errors if prior is None else np.concatenate([errors, prior.residuals(vector)])

        with np.errstate(over='ignore', invalid='ignore'):
            if theta is None:  # a few iterations from each start tell the basins apart
                iterations = _START_ITERATIONS * (free.size + 1)
                starts += [_linear_first(residuals, structure, start, lower, upper, iterations)
                           for start in starts] if structure.coupling else []
                free = min((least_squares(residuals, start, bounds=(lower, upper),
                                          x_scale='jac', max_nfev=iterations)
                            for start in starts),
                           key=lambda r: r.cost if np.isfinite(r.cost) else math.inf).x
            result = least_squares(residuals, free, bounds=(lower, upper), x_scale='jac')
        # Out of evaluations (status 0) is not fatal: the next pass goes on from there,
        # and the held-out fit judges the last one.
        if result.status < 0 or not np.all(np.isfinite(result.x)) or \
                not np.isfinite(result.cost):
            raise IdentificationError(f'{axis} fit did not converge: {result.message}')
        free = result.x
        theta = full(free)
        # Maximum likelihood for independent sensor noise of unknown levels: weight each
        # state by its residual, not by its spread (a noisy w no longer outweighs theta).
        rms = np.sqrt(np.mean(data_residuals(free).reshape(-1, structure.simulated) ** 2,
                              axis=0))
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
                   actuator_rate=servo[1] if servo else math.inf,
                   parameters=dict(zip(names, theta.tolist())), intervals=intervals, fit=fit,
                   poles=np.sort_complex(poles), zeros=np.sort_complex(zeros),
                   warnings=warnings, held_out=held)


def _linear_first(residuals: Callable[[np.ndarray], np.ndarray], structure: Structure,
                  start: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                  iterations: int) -> np.ndarray:
    """
    Return ``start`` after a few iterations with its coupling gains held at zero.

    The equation-error guesses of noisy data carry wild quadratic-damping gains (the
    smoothed noise squared); started with them, the steering fit of a sway velocity
    buried in its noise settled on an equivalent realisation 100x off (the right poles,
    a worse cost); from the linear model first it finds the right one.  One more start
    each, not instead: noise-free depth data need their quadratic gains from the start.
    """
    first = structure.model_parameters
    couplings = slice(first, first + len(structure.coupling) * len(structure.dynamic_rows))
    linear = np.ones(start.size, dtype=bool)
    linear[couplings] = False
    start = start.copy()
    start[couplings] = 0.0

    def reduced(vector: np.ndarray) -> np.ndarray:
        full = start.copy()
        full[linear] = vector
        return residuals(full)

    result = least_squares(reduced, start[linear], bounds=(lower[linear], upper[linear]),
                           x_scale='jac', max_nfev=iterations)
    start[linear] = result.x
    return start


def _check_excitation(axis: str, structure: Structure, data: np.ndarray,
                      commands: np.ndarray) -> None:
    if float(np.ptp(commands)) <= 1e-9 * max(1.0, float(np.abs(commands).max())):
        raise IdentificationError(
            f'no excitation: the {structure.actuator} command is constant in the {axis} data')
    for k in structure.dynamic_rows:
        if never_moves(data[:, k]):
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


def held_out_fit(fit: AxisFit, segments: Sequence[Segment],
                 settings: FitSettings = FitSettings()) -> Dict[str, float]:
    """
    Return the fit (NRMSE %) of ``fit`` on the held-out part of ``segments``, per state.

    For the noise-free truth of an experiment flown with sensor noise (the bench's
    measure): each held-out window is predicted from its best initial state, as in
    the fit, and compared with the true states.
    """
    structure = fit.structure
    theta = np.array([fit.parameters[name] for name in structure.parameter_names()])
    servo = (fit.actuator_time_constant, fit.actuator_rate) if structure.measured_input \
        else None
    windows = []
    for segment in segments:
        data = segment.model_data(structure)
        split = int(round(data.shape[0] * (1.0 - settings.holdout)))
        scale = _noise_levels(data[:, :structure.simulated])
        inputs = _simulated_couplings(
            structure, theta, fit.speed, segment.sample_time, data,
            reconstruct_inputs(structure, data, segment.commands, servo, segment.sample_time,
                               segment.actuator_path),
            settings.window, scale)
        windows.append(_Windows.cut(structure, data[split:], inputs[split:], settings.window))
    return _held_out_fit(structure, theta, fit.speed, segments[0].sample_time, windows,
                         scale)[0]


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


def identify(segments: Sequence[Segment], settings: FitSettings = FitSettings(),
             nominal: Optional[Callable[[str, float], Optional[LinearModel]]] = None
             ) -> Dict[str, Dict[float, AxisFit]]:
    """
    Fit every axis at every operating speed found in ``segments``.

    Segments of one axis whose speeds differ by less than 0.05 m/s are fitted
    together.  Returns ``{axis: {speed: AxisFit}}``, speeds rounded to mm/s.

    :param nominal: ``nominal(axis, speed)``, the vehicle file's model of the axis at
        that speed (m/s) or None: one more start of each fit (:func:`fit_axis`).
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
        result = fit_axis(members, settings,
                          nominal(axis, operating_speed(members)) if nominal else None)
        fits.setdefault(axis, {})[round(result.speed, 3)] = result
    return {axis: dict(sorted(fits[axis].items())) for axis in AXES if axis in fits}
