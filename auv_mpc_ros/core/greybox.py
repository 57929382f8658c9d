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
The grey-box model structures of the three axes and their simulation over data windows.

Speed ``u' = a u + b T + c`` with the thrust lag ``T' = (T_c - T) / tau``
driven by the command; steering ``[v, r, psi]`` and depth ``[w, q, z, theta]``
with the kinematic rows fixed (``psi' = r``, ``theta' = q``, ``z' = w - U theta``)
and every other entry of A and B free, driven by the measured fin position.
Besides the paper's linear terms, the force and moment rows carry nuisance terms
that are fitted and then left out of the model: a bias (trim) and measured
states of the other axes (roll for steering, surge for depth), so that the
decoupled block is estimated without their bias.  The quadratic cross-flow
damping (``N_rr r|r|`` outweighs the linear yaw damping above ~2.5 deg/s, ``M_qq
q|q|`` the linear pitch damping above ~1.3 deg/s) is such a nuisance term too, an
input of the previous fit's simulated states (:func:`substep_states`).

Within each sample the fin moves along the fitted servo (first-order lag with a
slew limit) from its measured position to the next one; the states are
integrated over :data:`SUBSTEPS` sub-steps by the exact exponential of the
linear part, the coupling inputs held over each sub-step.
"""

from dataclasses import dataclass, replace
import math
from typing import List, Optional, Tuple

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import savgol_filter

from .models import zoh

#: Sub-steps per sample over which the inputs are reconstructed and the states integrated.
SUBSTEPS = 5
#: Samples of the Savitzky-Golay smoothings of the equation-error initial guesses.
GUESS_SMOOTHING = (5, 11, 21)


@dataclass(frozen=True)
class Structure:
    """
    The grey-box structure of one axis.

    :param states: the paper's state names; ``fields`` the VehicleState fields.
    :param actuator: VehicleState field of the actuator position (also the command).
    :param free_A: (row, column) of the free entries of A; ``free_B`` rows of B.
    :param kinematics: fixed entries (row, column, value, times_speed): the
        value is multiplied by the operating speed when ``times_speed``.
    :param dynamic_rows: rows with a bias and the nuisance terms.
    :param measured_input: True: driven by the measured actuator position (the
        servo is fitted apart); False: by the command through a fitted lag.
    :param coupling: VehicleState fields of other axes, measured inputs of the rows.
    :param nuisance: VehicleState fields of states simulated after the model's (indices
        from ``len(states)`` on) and fitted with it, but left out of the model: the roll
        mode of the steering axis, which the decoupled model neglects.
    """

    states: Tuple[str, ...]
    fields: Tuple[str, ...]
    units: Tuple[str, ...]
    actuator: str
    input_unit: str
    output: str
    free_A: Tuple[Tuple[int, int], ...]
    free_B: Tuple[int, ...]
    kinematics: Tuple[Tuple[int, int, float, bool], ...]
    dynamic_rows: Tuple[int, ...]
    measured_input: bool = True
    coupling: Tuple[str, ...] = ()
    nuisance: Tuple[str, ...] = ()

    @property
    def size(self) -> int:
        """Return the number of states of the identified model."""
        return len(self.states)

    @property
    def n(self) -> int:
        """Return the number of fitted states (model and nuisance, without the actuator)."""
        return len(self.states) + len(self.nuisance)

    @property
    def simulated_names(self) -> Tuple[str, ...]:
        """Return the names of the simulated states (model, nuisance, lagged thrust)."""
        return self.states + self.nuisance + (() if self.measured_input else (self.actuator,))

    @property
    def simulated(self) -> int:
        """Return the number of simulated states (the lagged thrust too for speed)."""
        return self.n if self.measured_input else self.n + 1

    @property
    def model_parameters(self) -> int:
        """Return how many leading parameters are entries of A and B."""
        return len(self.free_A) + len(self.free_B)

    def in_model(self, name: str) -> bool:
        """Return whether parameter ``name`` is an entry of the identified model's A or B."""
        indices = [int(k) - 1 for k in name[2:-1].split(',')] if name[:2] in ('A[', 'B[') \
            else [self.size]
        return max(indices) < self.size

    def without_nuisance(self) -> 'Structure':
        """Return the structure without its nuisance states (for a vehicle that does not roll)."""
        size = self.size
        return replace(self, free_A=tuple((i, j) for i, j in self.free_A if max(i, j) < size),
                       free_B=tuple(i for i in self.free_B if i < size),
                       kinematics=tuple(k for k in self.kinematics if max(k[:2]) < size),
                       dynamic_rows=tuple(i for i in self.dynamic_rows if i < size),
                       nuisance=())

    def parameter_names(self) -> List[str]:
        """Return the names of the fitted parameters, in vector order."""
        rows = self.dynamic_rows
        return ([f'A[{i + 1},{j + 1}]' for i, j in self.free_A]
                + [f'B[{i + 1}]' for i in self.free_B]
                + [f'{name}->{i + 1}' for name in self.coupling for i in rows]
                + [f'bias[{i + 1}]' for i in rows] + ['tau'])

    def matrices(self, theta: np.ndarray, speed: float):
        """Return A, B, coupling gains E, bias and tau of ``theta`` at ``speed`` (m/s)."""
        n = self.n
        A = np.zeros((n, n))
        for i, j, value, times_speed in self.kinematics:
            A[i, j] = value * speed if times_speed else value
        values = iter(theta)
        for i, j in self.free_A:
            A[i, j] = next(values)
        B = np.zeros(n)
        for i in self.free_B:
            B[i] = next(values)
        E = np.zeros((n, len(self.coupling)))
        for c in range(E.shape[1]):
            for i in self.dynamic_rows:
                E[i, c] = next(values)
        bias = np.zeros(n)
        for i in self.dynamic_rows:
            bias[i] = next(values)
        return A, B, E, bias, next(values)


def fit_actuator(position: np.ndarray, commands: np.ndarray,
                 sample_time: float) -> Tuple[float, float]:
    """
    Fit the fin servo (lag ``tau`` s, slew limit ``rate`` rad/s) from command to position.

    Each sample is predicted from the measured position one sample before;
    returns (tau, rate) by :func:`scipy.optimize.least_squares`.
    """
    def residuals(logs):
        tau, rate = np.exp(logs)
        return actuator_path(position[:-1], commands[:-1], tau, rate,
                             sample_time)[0][:, -1] - position[1:]

    # In logarithms: a servo much faster than the sample leaves almost no gradient in tau.
    # The rate from the fastest move seen: a slew limit that never binds has no gradient.
    fastest = float(np.abs(np.diff(position)).max(initial=0.0)) / sample_time
    guess = np.log([min(max(thrust_lag(position, commands, sample_time), 2e-3), 4.0),
                    min(max(1.5 * fastest, 2e-3), 50.0)])
    lower, upper = np.log([1e-5, 1e-3]), np.log([5.0, 100.0])
    result = least_squares(residuals, guess, bounds=(lower, upper))
    # Positions that reach every command within a sample bound the servo from below only:
    # take the fastest the data allow (the paper's instantaneous fins), not the guess.
    tolerance = np.sqrt(np.mean(result.fun ** 2)) + 1e-9 * float(np.ptp(position))
    for faster in ((lower[0], upper[1]), (result.x[0], upper[1]), (lower[0], result.x[1])):
        if np.sqrt(np.mean(residuals(np.array(faster)) ** 2)) <= tolerance:
            return float(np.exp(faster[0])), float(np.exp(faster[1]))
    tau, rate = np.exp(result.x)
    return float(tau), float(rate)


def actuator_path(start: np.ndarray, commands: np.ndarray, tau: float, rate: float,
                  sample_time: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the servo's positions at the SUBSTEPS + 1 sub-instants and its mean over each sub-step.

    The servo ``p' = clip((command - p) / tau, -rate, rate)`` (the plant's), solved
    exactly from each ``start``: at the slew limit while the gap exceeds ``rate * tau``,
    then exponentially.  The means (samples x SUBSTEPS) are the inputs a sub-step's
    exact integration takes: the mean of a sub-step's end positions made a servo
    much faster than the sub-step (the paper's instantaneous fins) act half a
    sub-step late.
    """
    h = sample_time / SUBSTEPS
    path = np.empty((start.size, SUBSTEPS + 1))
    mean = np.empty((start.size, SUBSTEPS))
    path[:, 0] = start
    for j in range(SUBSTEPS):
        gap = commands - path[:, j]
        size = np.abs(gap)
        slewing = np.minimum(np.maximum(size - rate * tau, 0.0) / rate, h)
        rest = h - slewing
        left = size - rate * slewing  # the gap when the exponential part begins
        decay = np.exp(-rest / tau)
        path[:, j + 1] = commands - np.sign(gap) * left * decay
        integral = (path[:, j] * slewing + np.sign(gap) * rate * slewing ** 2 / 2.0
                    + commands * rest - np.sign(gap) * left * tau * (1.0 - decay))
        mean[:, j] = integral / h
    return path, mean


def reconstruct_inputs(structure: Structure, data: np.ndarray, commands: np.ndarray,
                       servo: Optional[Tuple[float, float]], sample_time: float,
                       measured_path: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the inputs over each sub-step of each sample: (samples - 1, SUBSTEPS, inputs).

    A measured-input structure gets the fin path (the ``measured_path``, samples x
    SUBSTEPS + 1, or that of the fitted ``servo`` (tau, rate) from each measured
    position), bent to meet the next position, and the couplings interpolated
    linearly; otherwise the held command.
    """
    if not structure.measured_input:
        return np.repeat(commands[:-1, None, None], SUBSTEPS, axis=1)
    n = structure.n
    if measured_path is not None:
        path = measured_path[:-1]
        middle = 0.5 * (path[:, 1:] + path[:, :-1])
    else:
        path, middle = actuator_path(data[:-1, n], commands[:-1], servo[0], servo[1],
                                     sample_time)
    # Bent to meet the next measured position: a ramp, whose sub-step means are its mid-values.
    middle = middle + (data[1:, n] - path[:, -1])[:, None] * (
        (np.arange(SUBSTEPS) + 0.5) / SUBSTEPS)[None, :]
    share = ((np.arange(SUBSTEPS) + 0.5) / SUBSTEPS)[None, :, None]
    couplings = data[:-1, None, n + 1:] * (1.0 - share) + data[1:, None, n + 1:] * share
    return np.concatenate([middle[:, :, None], couplings], axis=2)


def substep(structure: Structure, theta: np.ndarray, speed: float,
            sample_time: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return phi_h and gamma_h of one sub-step of ``theta`` (``sample_time`` / SUBSTEPS s).

    x(t + h) = phi_h x(t) + gamma_h [u; 1]: the exact response to the inputs u held
    over the sub-step (the last column carries the bias); for the speed structure x
    ends with the lagged thrust and u is the command.
    """
    A, B, E, bias, tau = structure.matrices(theta, speed)
    n = structure.n
    if structure.measured_input:
        big, inputs = A, np.column_stack([B, E])
    else:
        big = np.zeros((n + 1, n + 1))
        big[:n, :n] = A
        big[:n, n] = B
        big[n, n] = -1.0 / tau
        inputs = np.zeros((n + 1, 1))
        inputs[n, 0] = 1.0 / tau
        bias = np.append(bias, 0.0)
    return zoh(big, np.column_stack([inputs, bias]), sample_time / SUBSTEPS)


def sampled(structure: Structure, theta: np.ndarray, speed: float,
            sample_time: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return Phi and the gains G (SUBSTEPS, states, inputs + 1) of one sample of ``theta``.

    x[k+1] = Phi x[k] + sum_j G_j [u_kj; 1]: the exact response to inputs held
    over each sub-step (:func:`substep`).
    """
    phi_h, gamma_h = substep(structure, theta, speed, sample_time)
    gains = np.empty((SUBSTEPS,) + gamma_h.shape)
    gains[-1] = gamma_h
    for j in range(SUBSTEPS - 2, -1, -1):
        gains[j] = phi_h @ gains[j + 1]
    return np.linalg.matrix_power(phi_h, SUBSTEPS), gains


def substep_states(structure: Structure, theta: np.ndarray, speed: float, sample_time: float,
                   states: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """
    Return the states at the sub-instants of each sample: (samples - 1, SUBSTEPS + 1, n).

    Each sample starts from its row of ``states`` (samples x n, e.g. a simulation of
    ``theta``) and is integrated exactly over the sub-steps with ``inputs`` (from
    :func:`reconstruct_inputs`) held over each: a measured-input structure only.
    """
    phi_h, gamma_h = substep(structure, theta, speed, sample_time)
    path = np.empty((states.shape[0] - 1, SUBSTEPS + 1, structure.n))
    path[:, 0] = states[:-1, :structure.n]
    for j in range(SUBSTEPS):
        path[:, j + 1] = (path[:, j] @ phi_h.T + inputs[:, j] @ gamma_h[:, :-1].T
                          + gamma_h[:, -1])
    return path


def predict(phi: np.ndarray, gains: np.ndarray, measured: np.ndarray, inputs: np.ndarray,
            scale: np.ndarray) -> np.ndarray:
    """
    Predict windows from their best initial states: (windows, samples + 1, states).

    ``measured`` (windows, samples + 1, states), ``inputs`` (windows, samples,
    SUBSTEPS, inputs) from :func:`reconstruct_inputs`.  The prediction is linear
    in a window's initial state x0, so x0 is the ``scale``-weighted least-squares
    fit to the window's own measurements (variable projection; MATLAB's
    ``compare`` estimates initial conditions the same way): a noisy first sample
    does not bias the model, and an unstable model is never simulated far.
    """
    samples = inputs.shape[1]
    if not (np.all(np.isfinite(phi)) and np.all(np.isfinite(gains))):
        # A trial model that overflows in one sample: no prediction, and least_squares
        # (which backs off from a non-finite residual) must not meet a failing lstsq.
        return np.full(measured.shape, np.nan)
    forcing = (np.einsum('jsm,wkjm->wks', gains[:, :, :-1], inputs)
               + gains[:, :, -1].sum(axis=0))
    forced = np.zeros_like(measured)
    free = np.empty((samples + 1,) + phi.shape)
    free[0] = np.eye(phi.shape[0])
    for k in range(samples):
        forced[:, k + 1] = forced[:, k] @ phi.T + forcing[:, k]
        free[k + 1] = phi @ free[k]
    weighted = (free / scale[None, :, None]).reshape(-1, phi.shape[0])
    target = ((measured - forced) / scale).reshape(measured.shape[0], -1)
    if not (np.all(np.isfinite(weighted)) and np.all(np.isfinite(target))):
        return np.full(measured.shape, np.nan)
    initial, *_ = np.linalg.lstsq(weighted, target.T, rcond=None)
    return forced + np.einsum('kij,wj->wki', free, initial.T)


def initial_guess(structure: Structure, data: np.ndarray, sample_time: float,
                  tau: float, smoothing: int = 11) -> np.ndarray:
    """
    Equation-error least squares: smoothed rates on states, inputs and 1.

    Rows with a free entry hold no fixed (kinematic) one, so each is a plain
    regression; Savitzky-Golay smoothing over ``smoothing`` samples keeps most sensor
    noise out of the rates.
    """
    n = structure.n
    couplings = len(structure.coupling)
    length = min(smoothing, data.shape[0] - 1 - (data.shape[0] % 2 == 0))
    rates = savgol_filter(data[:, :n], length, 2, deriv=1, delta=sample_time, axis=0)
    smooth = savgol_filter(data[:, :n + 1 + couplings], length, 2, axis=0)
    regressors = np.column_stack([smooth, np.ones(data.shape[0])])
    extra = list(range(n + 1, regressors.shape[1]))
    values = {}
    for row in range(n):
        use = [j for i, j in structure.free_A if i == row]
        use += [n] if row in structure.free_B else []
        use += extra if row in structure.dynamic_rows else []
        if use:
            solution, *_ = np.linalg.lstsq(regressors[:, use], rates[:, row], rcond=None)
            values.update({(row, j): value for j, value in zip(use, solution)})
    return np.array([values[(i, j)] for i, j in structure.free_A]
                    + [values[(i, n)] for i in structure.free_B]
                    + [values[(i, j)] for j in extra for i in structure.dynamic_rows]
                    + [tau])


def thrust_lag(thrust: np.ndarray, commands: np.ndarray, sample_time: float) -> float:
    """First-order lag (s) from the regression T[k+1] - T[k] = g (T_c[k] - T[k])."""
    moved = commands[:-1] - thrust[:-1]
    denominator = float(moved @ moved)
    gain = float(moved @ np.diff(thrust)) / denominator if denominator > 0 else 0.5
    return -sample_time / math.log(1.0 - min(max(gain, 1e-3), 1.0 - 1e-3))
