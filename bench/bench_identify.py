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
   controllers' filters assume (``auv_mpc_identify --noise shipped``), 200 s and
   2000 s per axis: every nonzero entry of the identified A, B against
   :func:`linearise` with its 95 % half-width, and the held-out fit of each state
   against the measured states and against the noise-free true ones (targets:
   within 5 %, fit >= 95 %); then, with noise, the median and worst entry errors
   over six seeds for each nominal model (the fit's extra start and prior: none,
   the params file's as auv_mpc_identify uses it, which for remus100 is the answer,
   and a wrong file's, every hydrodynamic coefficient 1.5x).
2. remus100-nomunk and remus100 at hydrodynamic_scale 0.6 and 1.5, identified
   (noise-free) at 1.0 and 1.54 m/s: the survey and the 100 m dive flown with the
   shipped models (remus100's own linearisation and surge model, whatever the
   vehicle), with the variant's exact linearisation at the identified speeds (what
   a perfect identification gives: where the identified models lose, the design
   does, not the identification) and with the identified ones: 2 % settling of
   depth and heading, depth overshoot, stern-plane and rudder reversals (sign
   changes of the command moves above 0.1 deg), max |pitch| and its excess over
   the depth MPC's pitch limit (the figure compared: a pitch-limited dive is
   fastest at the limit, so a lower pitch within it is no merit); the dive's bound
   (the 98 m into the 2 % band at the steepest steady descent,
   :mod:`auv_mpc_ros.core.dive_bound`) and whether the identified dive settles
   within 1.1x of it.
3. The 100 m dive on hydrodynamic_scale 1.5 flown with remus100's linearisation
   at several hydrodynamic scales of the model: how the figures depend on the
   direction of a model error.

Prints tables; asserts nothing.  Run: .venv/bin/python bench/bench_identify.py
(about 6 minutes on a quiet machine).
"""

import contextlib
from dataclasses import replace
import io
import math
from pathlib import Path
import tempfile
from typing import Dict

from auv_mpc_ros import identify_cli
from auv_mpc_ros.core.autopilot import Autopilot, match_plant
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.dive_bound import steepest_descent
from auv_mpc_ros.core.identification import AxisFit
from auv_mpc_ros.core.identification_experiment import (
    command_limits, Excitation, experiment_controllers, run_experiment)
from auv_mpc_ros.core.identification_fit import held_out_fit, identify
from auv_mpc_ros.core.identified_models import (
    identified_params, models_document, params_document)
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.plants import actuator_limits, make_plant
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
#: Entries of the structures that are fixed (kinematics), left out of the error summary.
FIXED_ENTRIES = {'steering': ('A[3,2]',), 'depth': ('A[3,1]', 'A[3,4]', 'A[4,2]')}


class _TruthRecorder:
    """A plant that also keeps the true state at each measurement (the noise-free truth)."""

    def __init__(self, plant):
        self._plant, self.truth = plant, []

    def measure(self):
        self.truth.append(self._plant.state.to_array())
        return self._plant.measure()

    def __getattr__(self, name):
        return getattr(self._plant, name)


#: The nominal models (the fit's extra start and prior) the recovery is run with: none,
#: the params file's (what auv_mpc_identify uses; for remus100 its own linearisation,
#: the answer) and a wrong file's (remus100 with every hydrodynamic coefficient 1.5x).
NOMINALS = {
    'none': lambda: None,
    'own file': lambda: _linearised_at(make_plant(load_params()['plant_simulator'])),
    'file 1.5x': lambda: _linearised_at(make_plant(
        {**load_params()['plant_simulator'], 'hydrodynamic_scale': 1.5})),
}


def _linearised_at(plant):
    return lambda axis, speed: linearise(plant, speed).get(axis)


def _recover(noise: str, duration: float, seed: int, nominal):
    """Fly the experiment at 1.54 m/s (sensor noise none or shipped) and fit; the results."""
    params = load_params()
    plant_params = {**params['plant_simulator'], 'seed': seed}
    if noise == 'shipped':
        plant_params.update(identify_cli.shipped_noise(params))
    params = {**params, 'plant_simulator': plant_params}
    plant = _TruthRecorder(make_plant(plant_params))
    matched = match_plant(experiment_controllers(params), 'remus100')
    excitation = Excitation(duration=duration, seed=seed)
    segments = run_experiment(plant, Autopilot.from_params(matched), [1.54],
                              command_limits=command_limits(matched), excitation=excitation)
    phase = round(excitation.settle / 0.2) + round(duration / 0.2)
    truth = np.reshape(plant.truth, (len(segments), phase, -1))[:, -segments[0].commands.size:]
    fits = identify(segments, nominal=nominal)
    true_fits = {axis: held_out_fit(fits[axis][1.54], [replace(segments[k], states=truth[k])])
                 for k, axis in enumerate(s.axis for s in segments)}
    return fits, true_fits, linearise(make_plant(params['plant_simulator']), 1.54)


def recovery(noise: str, duration: float = Excitation().duration,
             nominal: str = 'own file') -> None:
    """
    Print identified against linearised entries of remus100 at 1.54 m/s (seed 0).

    The held-out fit is printed twice: against the measured states (what the report
    shows; with sensor noise it cannot reach 100 %: the noise floor) and against the
    noise-free true states of the same run (the model's own accuracy), each held-out
    window predicted from its best initial state.  With noise, the median 95 %
    half-width of the model entries says what the data can determine.
    """
    fits, true_fits, linear = _recover(noise, duration, 0, NOMINALS[nominal]())
    print(f'\n== remus100 at 1.54 m/s, sensor noise: {noise}, {duration:g} s per axis, '
          f'nominal: {nominal}, seed 0')
    print(f'{"axis":>9} {"entry":>7} {"linearised":>11} {"identified":>11} {"error %":>8} '
          f'{"95 % +/- %":>10}')
    for axis in ('steering', 'depth'):
        fit = fits[axis][1.54]
        worst, widths = 0.0, []
        for name, (ours, theirs) in _entries(axis, fit.model, linear[axis]).items():
            error = 100.0 * (ours - theirs) / theirs
            worst = max(worst, abs(error))
            half = 100.0 * fit.intervals.get(name, math.nan) / abs(theirs)
            widths += [] if math.isnan(half) else [half]
            print(f'{axis:>9} {name:>7} {theirs:>11.4g} {ours:>11.4g} {error:>8.1f} '
                  f'{half:>10.1f}')
        print(f'{axis:>9} worst entry error {worst:.1f} %, median 95 % half-width '
              f'{np.median(widths):.1f} %')
        print(f'{axis:>9} held-out fit, measured: '
              + ', '.join(f'{n} {v:.1f}' for n, v in fit.fit.items()) + ' %')
        print(f'{axis:>9} held-out fit, true states: '
              + ', '.join(f'{n} {v:.1f}' for n, v in true_fits[axis].items()) + ' %')
    speed = fits['speed'][1.54]
    reference = {'a': -2 * 1.62 * 1.54 / 31.41, 'b': 0.9 / 31.41, 'tau': 0.5}
    found = {'a': speed.model.A[0, 0], 'b': speed.model.B[0, 0],
             'tau': speed.actuator_time_constant}
    print('    speed ' + ', '.join(
        f'{k} {found[k]:.4g} (linearised {reference[k]:.4g}, '
        f'{100 * (found[k] - reference[k]) / reference[k]:+.1f} %)' for k in reference)
        + f', held-out fit u {speed.fit["u"]:.1f} % measured, '
        f'{true_fits["speed"]["u"]:.1f} % true')


def noisy_recovery(seeds=range(6), duration: float = Excitation().duration) -> None:
    """
    Print, per nominal, the entry errors with the shipped sensor noise over ``seeds``.

    Each seed is another sensor-noise draw and another PRBS: per entry the median
    and the worst |error| over the seeds, and the least held-out fit against the
    true states.  One seed says little: the errors spread over a factor of ten.
    """
    print(f'\n== remus100 at 1.54 m/s, shipped sensor noise, {duration:g} s per axis, '
          f'seeds {list(seeds)}: |error| % median / worst over the seeds')
    for label, make in NOMINALS.items():
        nominal = make()
        errors: Dict[str, list] = {}
        least: Dict[str, float] = {}
        for seed in seeds:
            fits, true_fits, linear = _recover('shipped', duration, seed, nominal)
            for axis in ('steering', 'depth'):
                model = fits[axis][1.54].model
                for name, (ours, theirs) in _entries(axis, model, linear[axis]).items():
                    if name not in FIXED_ENTRIES[axis]:
                        errors.setdefault(f'{axis} {name}', []).append(
                            abs(100.0 * (ours - theirs) / theirs))
                for state, value in true_fits[axis].items():
                    least[state] = min(least.get(state, math.inf), value)
        print(f'  nominal {label}: ' + ', '.join(
            f'{name} {np.median(v):.0f}/{max(v):.0f}' for name, v in errors.items()))
        worst = max(errors, key=lambda name: max(errors[name]))
        print(f'  nominal {label}: worst {worst} {max(errors[worst]):.0f} %; least held-out '
              'fit, true states: ' + ', '.join(f'{n} {v:.1f}' for n, v in least.items()) + ' %')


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


PITCH, PITCH_EXCESS = 'max |pitch| deg', 'over pitch limit deg'
#: The figures compared (smaller is no worse).  max |pitch| only by its excess over the
#: depth MPC's pitch limit: the dive is pitch-limited, so holding the limit is the fastest
#: descent, and a lower pitch within it (a model that overrates the stern plane) no merit.
COMPARED = ('depth settle s', 'heading settle s', 'depth overshoot m', 'stern reversals',
            'rudder reversals', PITCH_EXCESS)
#: The models flown on each variant: remus100's, the variant's exact ones, the identified.
SOURCES = ('shipped', 'exact', 'identified')


def fly(params, scenario: str, dive_duration: float = 300.0) -> Dict[str, float]:
    """Fly ``scenario`` with ``params`` (the dive for ``dive_duration`` s); the figures."""
    trajectory = run_scenario(scenario, 'remus100', params,
                              duration=dive_duration if scenario == 'paper-depth' else None)
    metrics = trajectory_metrics(trajectory, params_limits(params))
    return {'depth settle s': metrics['depth'].settling_time,
            'heading settle s': metrics['steering'].settling_time,
            'depth overshoot m': metrics['depth'].overshoot,
            'stern reversals': reversals(trajectory.command('depth')),
            'rudder reversals': reversals(trajectory.command('steering')),
            **pitch_figures(trajectory.field('pitch'),
                            params['depth_controller']['limits.pitch_max'])}


def pitch_figures(pitch: np.ndarray, pitch_max: float) -> Dict[str, float]:
    """Return max |pitch| and its excess over ``pitch_max`` (0 within it), in deg."""
    largest = math.degrees(float(np.abs(pitch).max()))
    return {PITCH: largest, PITCH_EXCESS: max(0.0, largest - math.degrees(pitch_max))}


def linearised_params(params, plant_params, speeds, path: Path):
    """
    Return ``params`` flying the linearisation of the plant of ``plant_params``.

    Its steering and depth models at ``speeds`` (m/s), with its fin lag, written to
    ``path`` as an identified-models file so that ``match_plant`` keeps them (it gives
    a vehicle the linearisation of its vehicle file, without the hydrodynamic_scale).
    """
    plant = make_plant(plant_params)
    lag = actuator_limits(plant_params).fin_time_constant
    fits = {axis: {} for axis in ('steering', 'depth')}
    for speed in speeds:
        for axis, model in linearise(plant, speed).items():
            fits[axis][speed] = AxisFit(
                axis=axis, speed=speed, model=model, actuator_time_constant=lag,
                actuator_rate=math.inf, parameters={}, intervals={}, fit={}, poles=np.array([]),
                zeros=np.array([]), warnings=(), held_out={})
    path.write_text(yaml.safe_dump(models_document(fits, {'data': 'linearised'})))
    return identified_params(params, fits, path)


def shipped_params(params, folder: Path):
    """
    Return ``params`` flying remus100's shipped models on whatever vehicle the plant is.

    remus100's linearisation at the schedule speeds (steering, depth) and its surge
    model, whatever the vehicle (a user's real vehicle has no exact linearisation).
    """
    speeds = params['steering_controller']['model.schedule_speeds']
    shipped = linearised_params(params, {'plant': 'remus100'}, speeds,
                                folder / 'shipped_models.yaml')
    shipped['speed_controller'].update({
        'model.source': 'identified', 'model.mass': 31.41, 'model.drag_coefficient': 1.62,
        'model.damping': 2 * 1.62 * 1.54, 'model.actuator_time_constant': 0.5})
    return shipped


def exact_params(params, identified, folder: Path):
    """
    Return ``identified`` with the variant's exact fin models at the identified speeds.

    The linearisation of the very plant flown (its vehicle file and hydrodynamic_scale);
    the speed model stays the identified one, so the fin models alone differ.
    """
    exact = linearised_params(params, params['plant_simulator'],
                              identified['depth_controller']['model.schedule_speeds'],
                              folder / 'exact_models.yaml')
    return {**exact, 'speed_controller': dict(identified['speed_controller'])}


def dive_bound(params) -> float:
    """Return the 100 m dive's bound (s): the 98 m into the 2 % band at the steepest descent."""
    depth = params['depth_controller']
    descent = steepest_descent(make_plant(params['plant_simulator']), 1.54,
                               depth['limits.pitch_max'], depth['limits.input_max'])
    return descent.time_bound(98.0)


def variant_params(base, label: str):
    """Return the params ``base`` with the plant of variant ``label``."""
    return {**base, 'plant_simulator': {**base['plant_simulator'], **VARIANTS[label]}}


def comparison(labels=tuple(VARIANTS)) -> None:
    """Print the shipped / exact / identified table of each variant, and the dive bound."""
    base = load_params()
    for label in labels:
        params = variant_params(base, label)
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
            flown = {'shipped': shipped_params(params, Path(folder)),
                     'exact': exact_params(params, identified, Path(folder)),
                     'identified': identified}
            bound = dive_bound(match_plant(params, 'remus100'))
            dive = max(300.0, 10.0 * math.ceil(0.15 * bound))  # 1.5x the bound, whole seconds
            table = {(scenario, source): fly(flown[source], scenario, dive)
                     for scenario in SCENARIOS for source in SOURCES}
        print(f'\n== {label}: 100 m dive bound {bound:.0f} s (1.1x = {1.1 * bound:.0f} s; '
              'the steepest steady descent, core/dive_bound.py)')
        _print_table(table)
        for scenario in SCENARIOS:
            for other in ('shipped', 'exact'):
                better = no_worse(table[scenario, 'identified'], table[scenario, other])
                print(f'{scenario:>12} identified no worse than {other} on '
                      f'{len(better)}/{len(COMPARED)}: ' + ', '.join(better))
        settle = table['paper-depth', 'identified']['depth settle s']
        verdict = 'yes' if settle is not None and settle <= 1.1 * bound else 'no'
        print(f'  identified dive settles within 1.1x the bound: {verdict}')


def model_error(label: str = 'scale 1.5', scales=(0.8, 1.0, 1.2, 1.5, 1.8)) -> None:
    """
    Print the 100 m dive on variant ``label`` flown with remus100's models at ``scales``.

    The steering and depth models are remus100's linearisation at hydrodynamic_scale
    ``scale`` (the schedule speeds; the surge model remus100's): how settling, overshoot
    and the pitch excess of one design follow the direction of the model's error.
    """
    base = load_params()
    params = variant_params(base, label)
    speeds = params['steering_controller']['model.schedule_speeds']
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        speed_model = shipped_params(params, Path(folder))['speed_controller']
        for scale in scales:
            flown = linearised_params(params, {'plant': 'remus100', 'hydrodynamic_scale': scale},
                                      speeds, Path(folder) / f'scale_{scale:g}.yaml')
            rows['paper-depth', f'x {scale:g}'] = fly(
                {**flown, 'speed_controller': speed_model}, 'paper-depth')
    print(f'\n== {label}: the 100 m dive with remus100 models at hydrodynamic_scale x')
    _print_table(rows)


def _print_table(table) -> None:
    names = list(next(iter(table.values())))
    print(f'{"scenario":>12} {"models":>10} ' + ' '.join(f'{n:>17}' for n in names))
    for (scenario, source), figures in table.items():
        print(f'{scenario:>12} {source:>10} ' + ' '.join(
            f'{_cell(figures[name]):>17}' for name in names))


def no_worse(figures: Dict[str, float], reference: Dict[str, float]) -> list:
    """Return the names of :data:`COMPARED` on which ``figures`` are no worse."""
    return [name for name in COMPARED if _better(figures[name], reference[name])]


def _better(identified, shipped) -> bool:
    """Return whether a figure (smaller is better; None = never settled) is no worse."""
    if shipped is None:
        return True
    return identified is not None and identified <= shipped * 1.001 + 1e-9


def _write_params(params, path: Path) -> None:
    path.write_text(yaml.safe_dump(params_document(params)))


def _cell(value) -> str:
    if value is None:
        return '-'
    return f'{value:.4g}' if isinstance(value, float) else str(value)


if __name__ == '__main__':
    recovery('none')
    recovery('shipped')
    recovery('shipped', 2000.0)
    noisy_recovery()
    comparison()
    model_error()
