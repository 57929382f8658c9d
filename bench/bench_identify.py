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
Identification figures: recovery of remus100's own linearisation, and identified vs shipped MPC.

1. remus100 identified at 1.54 m/s, without noise and with the sensor noise the
   controllers' filters assume (``auv_mpc_identify --noise shipped``): every
   nonzero entry of the identified A, B against :func:`linearise`, and the
   held-out fit of each axis (targets: within 5 %, fit >= 95 %).
2. remus100-nomunk and remus100 at hydrodynamic_scale 0.6 and 1.5, identified
   at 1.0 and 1.54 m/s: the survey and the 100 m dive flown with the shipped
   models (remus100's linearisation) and with the identified ones: 2 % settling
   of depth and heading, depth overshoot, stern-plane and rudder reversals
   (sign changes of the command move above 0.1 deg), max |pitch|.

Prints tables; asserts nothing.  Run: .venv/bin/python bench/bench_identify.py
(several minutes: one experiment per vehicle, speed and axis).
"""

import contextlib
import io
import math
from pathlib import Path
import tempfile
from typing import Dict

from auv_mpc_ros import identify_cli
from auv_mpc_ros.core.autopilot import Autopilot, match_plant
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.identification import identify
from auv_mpc_ros.core.identification_experiment import run_experiment
from auv_mpc_ros.core.identified_models import params_document
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.remus100 import linearise
from auv_mpc_ros.core.simulation import run_scenario
import numpy as np
import yaml

SCENARIOS = ('survey', 'paper-depth')
VARIANTS = {'remus100-nomunk': {'vehicle': 'remus100-nomunk'},
            'scale 0.6': {'hydrodynamic_scale': 0.6},
            'scale 1.5': {'hydrodynamic_scale': 1.5}}
REVERSAL_BAND = math.radians(0.1)
#: Identified speeds: those the survey (1.54 then 1.0 m/s) and the dive fly.
SPEEDS = (1.0, 1.54)


def recovery(noise: str) -> None:
    """Print identified against linearised entries of remus100 at 1.54 m/s."""
    params = load_params()
    plant_params = dict(params['plant_simulator'])
    if noise == 'shipped':
        plant_params.update(identify_cli.shipped_noise(params))
    params = {**params, 'plant_simulator': plant_params}
    plant = make_plant(plant_params)
    autopilot = Autopilot.from_params(match_plant(params, 'remus100'))
    fits = identify(run_experiment(plant, autopilot, [1.54]))
    linear = linearise(make_plant(params['plant_simulator']), 1.54)
    print(f'\n== remus100 at 1.54 m/s, sensor noise: {noise}')
    print(f'{"axis":>9} {"entry":>7} {"linearised":>11} {"identified":>11} {"error %":>8}')
    for axis in ('steering', 'depth'):
        fit = fits[axis][1.54]
        worst = 0.0
        for name, (ours, theirs) in _entries(axis, fit.model, linear[axis]).items():
            error = 100.0 * (ours - theirs) / theirs
            worst = max(worst, abs(error))
            print(f'{axis:>9} {name:>7} {theirs:>11.4g} {ours:>11.4g} {error:>8.1f}')
        print(f'{axis:>9} worst entry error {worst:.1f} %, held-out fit '
              + ', '.join(f'{k} {v:.1f} %' for k, v in fit.fit.items()))
    speed = fits['speed'][1.54]
    reference = {'a': -2 * 1.62 * 1.54 / 31.41, 'b': 0.9 / 31.41, 'tau': 0.5}
    found = {'a': speed.model.A[0, 0], 'b': speed.model.B[0, 0],
             'tau': speed.actuator_time_constant}
    print('    speed ' + ', '.join(
        f'{k} {found[k]:.4g} (linearised {reference[k]:.4g}, '
        f'{100 * (found[k] - reference[k]) / reference[k]:+.1f} %)' for k in reference)
        + f', held-out fit u {speed.fit["u"]:.1f} %')


def _entries(axis: str, model, reference) -> Dict[str, tuple]:
    """Every nonzero entry of the linearisation's A and B, with the identified value."""
    del axis
    entries = {f'A[{i + 1},{j + 1}]': (model.A[i, j], value)
               for (i, j), value in np.ndenumerate(reference.A) if abs(value) > 1e-9}
    entries.update({f'B[{i + 1}]': (model.B[i, 0], value)
                    for (i, _), value in np.ndenumerate(reference.B) if abs(value) > 1e-9})
    return entries


def reversals(command: np.ndarray) -> int:
    """Count sign changes of the command moves larger than REVERSAL_BAND."""
    moves = np.diff(command)
    signs = np.sign(moves[np.abs(moves) > REVERSAL_BAND])
    return int(np.count_nonzero(np.diff(signs)))


def fly(params, scenario: str) -> Dict[str, float]:
    """Fly ``scenario`` with ``params``; return the table's figures."""
    trajectory = run_scenario(scenario, 'remus100', params)
    metrics = trajectory_metrics(trajectory, params_limits(params))
    return {'depth settle s': metrics['depth'].settling_time,
            'heading settle s': metrics['steering'].settling_time,
            'depth overshoot m': metrics['depth'].overshoot,
            'stern reversals': reversals(trajectory.command('depth')),
            'rudder reversals': reversals(trajectory.command('steering')),
            'max |pitch| deg': math.degrees(np.abs(trajectory.field('pitch')).max())}


def comparison() -> None:
    """Print the shipped-vs-identified table of each variant."""
    base = load_params()
    for label, change in VARIANTS.items():
        params = {**base, 'plant_simulator': {**base['plant_simulator'], **change}}
        with tempfile.TemporaryDirectory() as folder:
            variant = Path(folder) / 'params.yaml'
            _write_params(params, variant)
            out = Path(folder) / 'identified'
            with contextlib.redirect_stdout(io.StringIO()):
                code = identify_cli.main(['--params-file', str(variant), '--out', str(out),
                                          '--speeds', *map(str, SPEEDS)])
            if code != 0:
                print(f'\n== {label}: identification failed')
                continue
            identified = load_params(out / 'identified_params.yaml')
            print(f'\n== {label}')
            header = None
            for scenario in SCENARIOS:
                for source, flown in (('shipped', params), ('identified', identified)):
                    figures = fly(flown, scenario)
                    if header is None:
                        header = f'{"scenario":>12} {"models":>10} ' + ' '.join(
                            f'{name:>17}' for name in figures)
                        print(header)
                    print(f'{scenario:>12} {source:>10} ' + ' '.join(
                        f'{_cell(value):>17}' for value in figures.values()))


def _write_params(params, path: Path) -> None:
    path.write_text(yaml.safe_dump(params_document(params)))


def _cell(value) -> str:
    if value is None:
        return '-'
    return f'{value:.3g}' if isinstance(value, float) else str(value)


if __name__ == '__main__':
    for level in ('none', 'shipped'):
        recovery(level)
    comparison()
