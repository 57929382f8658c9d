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
Linear models of the three decoupled AUV subsystems (Prasad & Swarup, section 2).

All numbers are SI: metres, seconds, radians, newtons.  The frames follow the
marine (SNAME/Fossen) convention of the paper: depth ``z`` positive down, pitch
``theta`` positive nose-up, heading ``psi`` positive clockwise seen from above.
"""

from dataclasses import dataclass, field
from typing import Sequence, Tuple

import numpy as np

# scipy.linalg (~0.1 s to import) is imported where used: a run started from the autopilot
# cache (core/autopilot_cache.py) designs nothing and never needs it.

#: Nominal surge speed of the paper's linearisation (m/s), REMUS 100 at 3 knots.
NOMINAL_SPEED = 1.54
#: Magnitude beyond which a measured value or set point is implausible (no physical state is
#: near it): the controllers reject it and the estimators restart.
IMPLAUSIBLE = 1e100


def _frozen_array(value, shape_name: str, ndim: int) -> np.ndarray:
    array = np.array(value, dtype=float)
    if array.ndim != ndim:
        raise ValueError(f'{shape_name} must be {ndim}-D, got shape {array.shape}')
    if not np.all(np.isfinite(array)):
        raise ValueError(f'{shape_name} has non-finite entries')
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class LinearModel:
    """
    A single-input single-output linear state-space model x' = A x + B u, y = C x.

    ``sample_time`` is ``None`` for a continuous-time model, otherwise the
    sample time in seconds of the difference equation x[k+1] = A x[k] + B u[k].
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    state_names: Tuple[str, ...]
    input_name: str
    output_name: str
    state_units: Tuple[str, ...]
    input_unit: str
    sample_time: float = None
    description: str = field(default='', compare=False)

    def __post_init__(self):
        A = _frozen_array(self.A, 'A', 2)
        B = _frozen_array(np.reshape(self.B, (-1, 1)), 'B', 2)
        C = _frozen_array(np.reshape(self.C, (1, -1)), 'C', 2)
        n = A.shape[0]
        if A.shape != (n, n) or B.shape != (n, 1) or C.shape != (1, n):
            raise ValueError(
                f'inconsistent shapes A{A.shape} B{B.shape} C{C.shape} for a SISO model')
        if len(self.state_names) != n or len(self.state_units) != n:
            raise ValueError(f'need {n} state names and units')
        if self.sample_time is not None and not self.sample_time > 0.0:
            raise ValueError(f'sample_time must be positive, got {self.sample_time}')
        object.__setattr__(self, 'A', A)
        object.__setattr__(self, 'B', B)
        object.__setattr__(self, 'C', C)
        object.__setattr__(self, 'state_names', tuple(self.state_names))
        object.__setattr__(self, 'state_units', tuple(self.state_units))

    @property
    def n_states(self) -> int:
        """Return the number of states."""
        return self.A.shape[0]

    @property
    def is_discrete(self) -> bool:
        """Tell whether this is a sampled (difference-equation) model."""
        return self.sample_time is not None

    def state_index(self, name: str) -> int:
        """Return the index of the state called ``name``; ValueError if there is none."""
        try:
            return self.state_names.index(name)
        except ValueError:
            raise ValueError(
                f'{name!r} is not a state of this model {self.state_names}') from None

    def select(self, names: Sequence[str]) -> 'LinearModel':
        """
        Return the sub-model on the states ``names``.

        Allowed only when the dropped states neither drive the kept ones nor the
        output (they are then unobservable and removing them changes no gain).
        """
        keep = [self.state_index(name) for name in names]
        drop = [i for i in range(self.n_states) if i not in keep]
        if drop and (np.any(self.A[np.ix_(keep, drop)]) or np.any(self.C[:, drop])):
            raise ValueError(
                f'states {[self.state_names[i] for i in drop]} feed the kept states or '
                'the output; they cannot be dropped')
        return LinearModel(
            A=self.A[np.ix_(keep, keep)], B=self.B[keep], C=self.C[:, keep],
            state_names=tuple(self.state_names[i] for i in keep),
            input_name=self.input_name, output_name=self.output_name,
            state_units=tuple(self.state_units[i] for i in keep),
            input_unit=self.input_unit, sample_time=self.sample_time,
            description=self.description)

    def discretise(self, sample_time: float) -> 'LinearModel':
        """Zero-order-hold discretisation at ``sample_time`` seconds (exact, via expm)."""
        if self.is_discrete:
            raise ValueError('model is already discrete')
        if not sample_time > 0.0:
            raise ValueError(f'sample_time must be positive, got {sample_time}')
        Ad, Bd = zoh(self.A, self.B, sample_time)
        return LinearModel(
            A=Ad, B=Bd, C=self.C, state_names=self.state_names,
            input_name=self.input_name, output_name=self.output_name,
            state_units=self.state_units, input_unit=self.input_unit,
            sample_time=sample_time, description=self.description)

    def eigenvalues(self) -> np.ndarray:
        """Return the eigenvalues of A (rad/s if continuous, dimensionless if discrete)."""
        return np.linalg.eigvals(self.A)


def zoh(A: np.ndarray, B: np.ndarray, sample_time: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Zero-order-hold discretisation of (A, B) at ``sample_time`` seconds.

    Uses the block exponential expm([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]].
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = A
    block[:n, n:] = B
    from scipy.linalg import expm
    phi = expm(block * sample_time)
    return phi[:n, :n], phi[:n, n:]


def speed_model(mass: float = 31.41, damping: float = 4.99,
                thrust_deduction: float = 0.1) -> LinearModel:
    """
    Surge model of eq. (1)-(3): M u' + R u = (1 - t_p) T, state [position, u].

    :param mass: M = m - X_u' (kg); REMUS 100: 30.48 + 0.93 = 31.41 kg.
    :param damping: R (kg/s).  The default 4.99 kg/s is the tangent of the
        quadratic drag 1.62 u|u| at the nominal 1.54 m/s, the right slope for a
        controller that works on increments (Delta u) around the operating point;
        the secant 2.49 kg/s would fit the absolute-speed model instead.
    :param thrust_deduction: t_p (dimensionless); the input is the propeller
        thrust T (N), so B = (1 - t_p) / M.
    """
    if not mass > 0.0 or damping < 0.0 or not 0.0 <= thrust_deduction < 1.0:
        raise ValueError(
            f'need mass > 0, damping >= 0, 0 <= t_p < 1; got {mass}, {damping}, '
            f'{thrust_deduction}')
    return LinearModel(
        A=[[0.0, 1.0], [0.0, -damping / mass]],
        B=[[0.0], [(1.0 - thrust_deduction) / mass]],
        C=[[0.0, 1.0]],
        state_names=('position', 'u'), input_name='thrust', output_name='u',
        state_units=('m', 'm/s'), input_unit='N',
        description='speed (surge), eq. (1)-(3)')


def steering_model() -> LinearModel:
    """Steering model of eq. (5)-(6) with the printed A, B; state [v, r, psi], input rudder."""
    return LinearModel(
        A=[[-1.0094, -0.6794, 0.0],
           [-0.5366, -0.8274, 0.0],
           [0.0, 1.0, 0.0]],
        B=[[0.2191], [-1.1868], [0.0]],
        C=[[0.0, 0.0, 1.0]],
        state_names=('v', 'r', 'psi'), input_name='rudder', output_name='psi',
        state_units=('m/s', 'rad/s', 'rad'), input_unit='rad',
        description='steering (yaw), eq. (5)-(6)')


def depth_model() -> LinearModel:
    """
    Depth model of eq. (7)-(8) with the printed A, B; state [w, q, z, theta], input stern plane.

    The printed A fixes the order: its third row z' = w - 1.54 theta is the
    depth kinematics and its fourth row theta' = q the pitch kinematics.  The
    model is open-loop unstable (eigenvalues +0.399 +/- 0.471i).
    """
    return LinearModel(
        A=[[-2.38, 1.57, 0.0, 0.0],
           [4.23, -1.19, 0.0, -0.70],
           [1.0, 0.0, 0.0, -NOMINAL_SPEED],
           [0.0, 1.0, 0.0, 0.0]],
        B=[[-1.37], [-3.83], [0.0], [0.0]],
        C=[[0.0, 0.0, 1.0, 0.0]],
        state_names=('w', 'q', 'z', 'theta'), input_name='stern_plane', output_name='z',
        state_units=('m/s', 'rad/s', 'm', 'rad'), input_unit='rad',
        description='depth (heave-pitch), eq. (7)-(8)')


def augment_discrete(model: LinearModel) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Integrator-augmented discrete model on x = [Delta x_m; y] with input Delta u.

    x(k+1) = [[A_m, 0], [C_m A_m, 1]] x(k) + [[B_m], [C_m B_m]] Delta u(k), y = [0 1] x.
    """
    if not model.is_discrete:
        raise ValueError('augment_discrete needs a discrete model; call discretise() first')
    n = model.n_states
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = model.A
    A[n:, :n] = model.C @ model.A
    A[n, n] = 1.0
    B = np.vstack([model.B, model.C @ model.B])
    C = np.zeros((1, n + 1))
    C[0, n] = 1.0
    return A, B, C


def augment_continuous(model: LinearModel) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Integrator-augmented continuous model of the paper's eq. (10)-(13).

    State [x_m'; y], input u': x' = [[A_m, 0], [C_m, 0]] x + [[B_m], [0]] u', y = [0 1] x.
    """
    if model.is_discrete:
        raise ValueError('augment_continuous needs a continuous-time model')
    n = model.n_states
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = model.A
    A[n:, :n] = model.C
    B = np.vstack([model.B, np.zeros((1, 1))])
    C = np.zeros((1, n + 1))
    C[0, n] = 1.0
    return A, B, C


def with_actuator_lag(model: LinearModel, time_constant: float) -> LinearModel:
    """
    Append a first-order actuator to ``model``: delta' = (delta_c - delta) / tau.

    The actuator position becomes the last state (named after the input), the
    command delta_c the new input.  Used when the servo lag (e.g. 0.1 s fins) is
    not negligible against the control period.

    :param time_constant: tau (s), > 0.
    """
    if model.is_discrete:
        raise ValueError('with_actuator_lag needs a continuous-time model')
    if not time_constant > 0.0:
        raise ValueError(f'actuator time constant must be positive, got {time_constant}')
    n = model.n_states
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = model.A
    A[:n, n:] = model.B
    A[n, n] = -1.0 / time_constant
    B = np.zeros((n + 1, 1))
    B[n, 0] = 1.0 / time_constant
    return LinearModel(
        A=A, B=B, C=np.append(model.C, 0.0), state_names=model.state_names + (model.input_name,),
        input_name=model.input_name, output_name=model.output_name,
        state_units=model.state_units + (model.input_unit,), input_unit=model.input_unit,
        description=f'{model.description} + {time_constant} s actuator lag')
