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
Design report: K_mpc and the closed-loop eigenvalues of the three autopilots.

For each subsystem, the discrete design the controllers run (Table II: Ts =
0.2 s, N = 5, Np = 50) and the continuous-time design of the paper's eq. (15)
with the same number of terms and Tp = Np Ts.
"""

from typing import Any, Dict, Mapping

import numpy as np

from .autopilot import AXES, controller_from_params, node_name
from .design import design_continuous, MpcDesign


def _complex_list(values: np.ndarray):
    return [[float(v.real), float(v.imag)] for v in np.sort_complex(values)]


def _design_entry(design: MpcDesign) -> Dict[str, Any]:
    eigenvalues = design.closed_loop_eigenvalues
    entry = {
        'laguerre_pole': design.pole,
        'laguerre_terms': design.terms,
        'horizon': design.horizon,
        'K_mpc': design.K_mpc[0].tolist(),
        'closed_loop_eigenvalues': _complex_list(eigenvalues),
        'stable': design.is_stable,
        'omega_condition_number': design.omega_condition_number,
    }
    if design.model.is_discrete:
        entry['sample_time'] = design.model.sample_time
        entry['spectral_radius'] = float(np.abs(eigenvalues).max())
    else:
        entry['max_real_part'] = float(eigenvalues.real.max())
    return entry


def design_report(params_by_node: Mapping[str, Mapping]) -> Dict[str, Any]:
    """
    Report every axis' designs as JSON-ready data.

    :param params_by_node: output of :func:`auv_mpc_ros.core.config.load_params`.
    """
    report = {}
    for axis in AXES:
        params = params_by_node[node_name(axis)]
        controller = controller_from_params(axis, params)
        model = controller.model
        settings = controller.settings
        continuous = design_continuous(
            model, params['continuous.laguerre_pole'], settings.laguerre_terms,
            params['continuous.prediction_time'],
            R=settings.input_rate_weight / settings.output_weight)
        report[axis] = {
            'model': {
                'description': model.description,
                'states': list(model.state_names),
                'input': f'{model.input_name} ({model.input_unit})',
                'output': model.output_name,
                'A': model.A.tolist(),
                'B': model.B[:, 0].tolist(),
                'open_loop_eigenvalues': _complex_list(model.eigenvalues()),
            },
            'augmented_states': [f'delta {name}' for name in model.state_names] + [
                f'{model.output_name} - r'],
            'discrete': _design_entry(controller.design),
            'continuous': _design_entry(continuous),
        }
    return report


def _format_complex(pair) -> str:
    real, imag = pair
    return f'{real:+.4f}' if abs(imag) < 1e-12 else f'{real:+.4f}{imag:+.4f}j'


def format_report(report: Mapping[str, Any]) -> str:
    """Render :func:`design_report` output as plain text."""
    lines = []
    for axis, entry in report.items():
        model = entry['model']
        lines.append(f'== {axis}: {model["description"]}')
        lines.append(f'   states {model["states"]}, input {model["input"]}, '
                     f'output {model["output"]}')
        lines.append('   open-loop eigenvalues: '
                     + ', '.join(_format_complex(v) for v in model['open_loop_eigenvalues']))
        lines.append(f'   augmented state x = [{", ".join(entry["augmented_states"])}]')
        for form, unit, margin in (('discrete', 'samples', 'spectral_radius'),
                                   ('continuous', 's', 'max_real_part')):
            design = entry[form]
            lines.append(
                f'   {form}: pole {design["laguerre_pole"]}, N {design["laguerre_terms"]}, '
                f'horizon {design["horizon"]} {unit}, cond(Omega) '
                f'{design["omega_condition_number"]:.3g}')
            lines.append('      K_mpc = [' + ', '.join(f'{k:.5g}' for k in design['K_mpc']) + ']')
            lines.append('      closed-loop eigenvalues: ' + ', '.join(
                _format_complex(v) for v in design['closed_loop_eigenvalues']))
            lines.append(f'      {margin.replace("_", " ")} {design[margin]:.4f} -> '
                         + ('stable' if design['stable'] else 'UNSTABLE'))
    return '\n'.join(lines)
