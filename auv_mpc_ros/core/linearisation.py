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
Linear models of the 6-DOF plant about level flight, beside the paper's.

:func:`linearise` differentiates the plant's equations of motion numerically
(central differences) into the paper's steering and depth subsystems;
:func:`comparison_table` sets their entries and eigenvalues beside the paper's.
"""

from typing import Dict, TYPE_CHECKING

import numpy as np

from .models import depth_model, LinearModel, NOMINAL_SPEED, steering_model
from .vehicle import Commands, STATE_FIELDS, VehicleState

if TYPE_CHECKING:  # the plant module imports this one
    from .remus100 import Remus100Plant

#: Per subsystem: the paper's model and the vehicle-state fields of its states and input.
_SUBSYSTEMS = {
    'steering': (steering_model, ('v', 'r', 'yaw'), 'rudder'),
    'depth': (depth_model, ('w', 'q', 'down', 'pitch'), 'stern_plane'),
}


def linearise(plant: 'Remus100Plant', speed: float = NOMINAL_SPEED,
              relative_step: float = 1e-7) -> Dict[str, LinearModel]:
    """
    Linearise ``plant`` about straight-and-level flight at ``speed`` by central differences.

    The fins are taken as the inputs (their actuator lag is left out, as in the
    paper).  Returns ``{'steering': [v, r, psi] <- rudder, 'depth': [w, q, z,
    theta] <- stern plane}`` as continuous-time :class:`LinearModel` with the
    state names of :mod:`auv_mpc_ros.core.models`.  With positive buoyancy the
    point is not an exact equilibrium (w' ~ (W - B)/(m - Z_w') there); the
    Jacobian is still the local linear model.

    :param plant: the plant (its parameters, scale and current are used).
    :param speed: surge speed of the operating point (m/s).
    :param relative_step: central-difference step per unit of the variable.
    """
    trim = VehicleState(u=speed, thrust=plant.trim_thrust(speed)).to_array()
    commands = Commands(thrust=plant.trim_thrust(speed))
    models = {}
    for name, (paper_model, state_fields, input_field) in _SUBSYSTEMS.items():
        paper = paper_model()
        rows = [STATE_FIELDS.index(f) for f in state_fields]
        columns = rows + [STATE_FIELDS.index(input_field)]
        jacobian = np.zeros((len(rows), len(columns)))
        for j, column in enumerate(columns):
            step = relative_step * max(1.0, abs(trim[column]))
            plus = trim.copy()
            minus = trim.copy()
            plus[column] += step
            minus[column] -= step
            rate_plus = plant.derivative(VehicleState.from_array(plus), commands)
            rate_minus = plant.derivative(VehicleState.from_array(minus), commands)
            jacobian[:, j] = (rate_plus[rows] - rate_minus[rows]) / (2.0 * step)
        models[name] = LinearModel(
            A=jacobian[:, :-1], B=jacobian[:, -1:], C=paper.C, state_names=paper.state_names,
            input_name=paper.input_name, output_name=paper.output_name,
            state_units=paper.state_units, input_unit=paper.input_unit,
            description=f'{name} of remus100 linearised at {speed} m/s')
    return models


def comparison_table(models: Dict[str, LinearModel]) -> str:
    """
    Return a markdown table comparing linearised A, B entries with the paper's.

    One row per nonzero entry of either model: paper value, remus100 value and
    their ratio.  ``models`` is the output of :func:`linearise`.
    """
    lines = ['| model | entry | paper | remus100 | ratio |', '|---|---|---|---|---|']
    for name, (paper_model, _, _) in _SUBSYSTEMS.items():
        paper = paper_model()
        ours = models[name]
        for matrix in ('A', 'B'):
            theirs_m = getattr(paper, matrix)
            ours_m = getattr(ours, matrix)
            for (i, j), theirs in np.ndenumerate(theirs_m):
                mine = ours_m[i, j]
                if abs(theirs) < 1e-9 and abs(mine) < 1e-3:
                    continue
                ratio = f'{mine / theirs:.2f}' if abs(theirs) > 1e-9 else '-'
                lines.append(f'| {name} | {matrix}[{i + 1},{j + 1}] | {theirs:.4g} '
                             f'| {mine:.4g} | {ratio} |')
        eig_paper = ', '.join(_format_complex(e) for e in np.sort_complex(paper.eigenvalues()))
        eig_ours = ', '.join(_format_complex(e) for e in np.sort_complex(ours.eigenvalues()))
        lines.append(f'| {name} | eigenvalues | {eig_paper} | {eig_ours} | |')
    return '\n'.join(lines)


def _format_complex(value: complex) -> str:
    if abs(value.imag) < 1e-9:
        return f'{value.real:.3f}'
    return f'{value.real:.3f}{value.imag:+.3f}i'
