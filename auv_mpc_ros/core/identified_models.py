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
Identified models on disk: the models file, the params file that selects them, the report.

``identified_models.yaml`` holds, per axis and operating speed, the identified
A and B (with state names and units), the actuator lag and the held-out fit.
``identified_params.yaml`` is a complete ROS 2 params file: the params the
experiment was flown with, with ``model.source: identified`` and
``model.identified_file`` (the models file) on the steering and depth
controllers, their ``model.schedule_speeds`` the identified speeds, and the
speed controller's ``model.mass``, ``model.damping`` and lag from the speed fit.
The nodes, ``auv_mpc_sim`` and ``auv_mpc_design`` take it with ``--params-file``.
"""

from functools import lru_cache
import math
import os
from pathlib import Path
from typing import Any, Dict, Mapping

import numpy as np
import yaml

from .identification import AxisFit, IdentificationError, speed_model_params, STRUCTURES
from .models import LinearModel

FIN_AXES = ('steering', 'depth')


def _complex(values) -> list:
    return [[float(v.real), float(v.imag)] for v in values]


def fit_entry(fit: AxisFit) -> Dict[str, Any]:
    """Return the JSON-ready record of one identified axis at one speed."""
    return {
        'speed': float(fit.speed),
        'A': fit.model.A.tolist(),
        'B': fit.model.B[:, 0].tolist(),
        'actuator_time_constant': fit.actuator_time_constant,
        'parameters': fit.parameters,
        'intervals_95': {name: (None if math.isnan(value) else value)
                         for name, value in fit.intervals.items()},
        'held_out_fit_percent': fit.fit,
        'poles': _complex(fit.poles),
        'zeros': _complex(fit.zeros),
        'warnings': list(fit.warnings),
    }


def models_document(fits: Mapping[str, Mapping[float, AxisFit]],
                    provenance: Mapping[str, Any]) -> Dict[str, Any]:
    """Return the models-file map: provenance and, per axis, the fits by speed."""
    axes = {}
    for axis, by_speed in fits.items():
        structure = STRUCTURES[axis]
        axes[axis] = {'states': list(structure.states), 'units': list(structure.units),
                      'input': f'{structure.actuator} ({structure.input_unit})',
                      'output': structure.output,
                      'models': [fit_entry(fit) for fit in by_speed.values()]}
    return {'source': 'identified', **dict(provenance), 'axes': axes}


@lru_cache(maxsize=32)
def _read_models(path: str, modified: float) -> Dict[str, Any]:
    with open(path) as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or not isinstance(document.get('axes'), dict):
        raise ValueError(f'{path}: not an identified-models file (no axes map)')
    return document


def identified_model(path: os.PathLike, axis: str, speed: float) -> LinearModel:
    """
    Return the model of ``axis`` identified nearest ``speed`` (m/s) in the models file.

    ValueError naming the file when it is missing, unreadable or lacks the axis.
    """
    text = os.fspath(path)
    if not text:
        raise ValueError('model.source identified needs model.identified_file (the '
                         'identified_models.yaml of auv_mpc_identify)')
    try:
        document = _read_models(text, os.path.getmtime(text))
    except (OSError, yaml.YAMLError) as error:
        raise ValueError(f'model.identified_file {text}: {error}') from None
    entry = document['axes'].get(axis)
    if not entry or not entry.get('models'):
        raise ValueError(f'{text}: no identified {axis} model')
    best = min(entry['models'], key=lambda m: abs(m['speed'] - speed))
    structure = STRUCTURES[axis]
    try:
        return LinearModel(
            A=best['A'], B=np.reshape(best['B'], (-1, 1)),
            C=[[1.0 if s == structure.output else 0.0 for s in structure.states]],
            state_names=structure.states, input_name=structure.actuator,
            output_name=structure.output, state_units=structure.units,
            input_unit=structure.input_unit,
            description=f'{axis} identified at {best["speed"]:g} m/s ({text})')
    except (KeyError, ValueError, TypeError) as error:
        raise ValueError(f'{text}: bad {axis} model: {error}') from None


def identified_params(params_by_node: Mapping[str, Mapping[str, Any]],
                      fits: Mapping[str, Mapping[float, AxisFit]],
                      models_path: Path) -> Dict[str, Dict[str, Any]]:
    """Return ``params_by_node`` with the controllers switched to the identified models."""
    params = {node: dict(values) for node, values in params_by_node.items()}
    for axis in FIN_AXES:
        if axis not in fits:
            continue
        by_speed = fits[axis]
        node = params[f'{axis}_controller']
        node['model.source'] = 'identified'
        node['model.identified_file'] = str(Path(models_path).resolve())
        node['model.schedule_speeds'] = [float(speed) for speed in by_speed]
        node['model.actuator_time_constant'] = float(np.mean(
            [fit.actuator_time_constant for fit in by_speed.values()]))
    if 'speed' in fits:
        speed = params['speed_controller']
        speed.update(speed_model_params(fits['speed'], speed['model.thrust_deduction']),
                     **{'model.source': 'identified'})
    return params


def params_document(params_by_node: Mapping[str, Mapping[str, Any]]) -> Dict[str, Any]:
    """Return a ROS 2 params-file map (``/**/<node>: ros__parameters``, nested names)."""
    document = {}
    for node, values in params_by_node.items():
        tree: Dict[str, Any] = {}
        for name, value in sorted(values.items()):
            *parents, leaf = name.split('.')
            branch = tree
            for parent in parents:
                branch = branch.setdefault(parent, {})
            branch[leaf] = float(value) if isinstance(value, np.floating) else value
        document[f'/**/{node}'] = {'ros__parameters': tree}
    return document


def report_text(fits: Mapping[str, Mapping[float, AxisFit]]) -> str:
    """Render the per-axis report: parameters +/- 95 %, held-out fit, poles, zeros, warnings."""
    lines = []
    for axis, by_speed in fits.items():
        structure = STRUCTURES[axis]
        for speed, fit in by_speed.items():
            lines.append(f'== {axis} at {speed:g} m/s: states {list(structure.states)}, input '
                         f'{structure.actuator} ({structure.input_unit}), lag '
                         f'{fit.actuator_time_constant:.3f} s')
            for name, value in fit.parameters.items():
                half = fit.intervals.get(name, math.nan)
                interval = '' if math.isnan(half) else f' +/- {half:.3g}'
                lines.append(f'   {name:>14} = {value:+.5g}{interval}')
            lines.append('   held-out fit (NRMSE %): ' + ', '.join(
                f'{name} {value:.1f}' for name, value in fit.fit.items()))
            lines.append('   poles: ' + ', '.join(_format(p) for p in fit.poles))
            lines.append('   zeros: ' + (', '.join(_format(z) for z in fit.zeros) or 'none'))
            lines += [f'   WARNING {warning}' for warning in fit.warnings]
    return '\n'.join(lines)


def _format(value: complex) -> str:
    if abs(value.imag) < 1e-9:
        return f'{value.real:+.4f}'
    return f'{value.real:+.4f}{value.imag:+.4f}j'


#: Held-out fit (%) of an axis output below which the model is not written.
MIN_OUTPUT_FIT = 50.0


def check_fits(fits: Mapping[str, Mapping[float, AxisFit]]) -> None:
    """
    Raise IdentificationError when a fit is unusable: non-finite, or not predicting.

    A model whose output fits the held-out data worse than :data:`MIN_OUTPUT_FIT`
    (e.g. a recorded run whose tail is steady cruise, which excites nothing) is refused.
    """
    for axis, by_speed in fits.items():
        for speed, fit in by_speed.items():
            if not (np.all(np.isfinite(fit.model.A)) and np.all(np.isfinite(fit.model.B))):
                raise IdentificationError(f'{axis} at {speed:g} m/s: non-finite model')
            if not fit.output_fit >= MIN_OUTPUT_FIT:
                raise IdentificationError(
                    f'the {axis} model at {speed:g} m/s does not predict the held-out data '
                    f'(fit {fit.output_fit:.1f} % of {STRUCTURES[axis].output}, need '
                    f'{MIN_OUTPUT_FIT:g} %): excite the whole record (auv_mpc_identify '
                    'without --csv flies an experiment)')
