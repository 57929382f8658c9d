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
``auv_mpc_identify``: fit the three MPC models to a vehicle's own manoeuvres.

Flies the closed-loop excitation experiment on the headless plant of the params
file (its ``plant_simulator.vehicle``, or ``--vehicle``), or over the ROS topics
of running nodes (``--ros``, :mod:`auv_mpc_ros.nodes.identification_node`), or
reads a recorded ``trajectory.csv`` (``--csv``), fits the grey-box models and writes, into
``--out``: ``identified_models.yaml``, ``identified_params.yaml`` (give it to
``auv_mpc_sim``, ``auv_mpc_design`` or the nodes with ``--params-file``),
``report.txt``, ``report.json`` and ``<axis>.png`` (held-out data against the
model).  Nothing is written unless every step succeeded.
"""

import argparse
import io
import json
import math
from pathlib import Path
import sys
from typing import Dict, Optional, Sequence

from auv_mpc_ros.core.autopilot import Autopilot, AXIS_SPECS, match_plant, node_name
from auv_mpc_ros.core.config import DEFAULT_NAMESPACE, load_params
from auv_mpc_ros.core.identification import AXES, FitSettings, IdentificationError
from auv_mpc_ros.core.identification_experiment import (
    command_limits, Excitation, experiment_controllers, experiment_phases, run_experiment,
    segments_from_csv)
from auv_mpc_ros.core.identification_fit import identify
from auv_mpc_ros.core.identified_models import (
    check_fits, fit_entry, identified_params, models_document, params_document, report_text)
from auv_mpc_ros.core.plants import make_plant, PLANTS
import yaml

PROGRAM = 'auv_mpc_identify'
MODELS_FILE = 'identified_models.yaml'
PARAMS_FILE = 'identified_params.yaml'
#: Sensor-noise group of the plant and the estimator entry that gives its level.
_NOISE_FROM_ESTIMATOR = {'position': ('depth', 'z'), 'angle': ('depth', 'theta'),
                         'linear_velocity': ('speed', 'u'), 'angular_velocity': ('depth', 'q')}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROGRAM, description='Identify the speed, steering and depth models of a vehicle '
        'from a closed-loop excitation experiment (or a recorded trajectory.csv) and write '
        'a params file that flies the MPCs with them.')
    parser.add_argument('--params-file', help='ROS 2 params file (default: config/auv_mpc.yaml)')
    parser.add_argument('--vehicle', help='vehicle file or shipped name instead of '
                        'plant_simulator.vehicle')
    parser.add_argument('--plant', choices=sorted(PLANTS), help='plant model (default: '
                        'plant_simulator.plant)')
    parser.add_argument('--hydrodynamic-scale', type=float,
                        help='factor on every hydrodynamic coefficient of the plant')
    parser.add_argument('--speeds', type=float, nargs='+', help='operating speeds (m/s); '
                        "default: the steering controller's model.schedule_speeds")
    parser.add_argument('--axes', nargs='+', choices=AXES, default=list(AXES))
    parser.add_argument('--duration', type=float, default=Excitation().duration,
                        help='dithered seconds per axis and speed')
    parser.add_argument('--noise', choices=('params', 'shipped'), default='params',
                        help="sensor noise of the experiment: the params file's, or the "
                        "levels the controllers' filters assume (estimator.measurement_std)")
    parser.add_argument('--csv', type=Path, help='identify from this recorded run instead')
    parser.add_argument('--ros', action='store_true', help='fly the experiment over the ROS '
                        'topics of a running plant_simulator (or vehicle) and controllers; the '
                        'plant takes its commands from cmd_dithered/* (docs/identification.md)')
    parser.add_argument('--namespace', default=DEFAULT_NAMESPACE,
                        help=f'--ros: namespace of the nodes (default {DEFAULT_NAMESPACE})')
    parser.add_argument('--lockstep', action='store_true', help='--ros: the running plant is '
                        'in lockstep (default: the lockstep parameter of the params file)')
    parser.add_argument('--depth', type=float, help='operating depth (m); default 30, or where '
                        'the vehicle is with --ros')
    parser.add_argument('--heading', type=float, help='operating heading (rad, clockwise from '
                        'north); default 0, or where the vehicle is with --ros')
    parser.add_argument('--settle', type=float, default=Excitation().settle,
                        help='undithered seconds before each axis and speed')
    parser.add_argument('--stall-timeout', type=float, default=10.0,
                        help='--ros: wall seconds without a state before giving up')
    parser.add_argument('--window', type=int, default=FitSettings().window,
                        help='samples per fit window')
    parser.add_argument('--out', type=Path, default=Path('runs') / 'identify',
                        help='output directory')
    return parser


def shipped_noise(params: Dict[str, Dict]) -> Dict[str, float]:
    """Return ``noise.*_std`` at the levels the controllers' state filters assume."""
    return {f'noise.{group}_std': float(params[node_name(axis)][
        f'estimator.measurement_std.{state}'])
        for group, (axis, state) in _NOISE_FROM_ESTIMATOR.items()}


def _vehicle_params(args: argparse.Namespace) -> Dict[str, Dict]:
    """Return the params file with the command line's vehicle, plant and scale."""
    params = load_params(args.params_file)
    plant = dict(params['plant_simulator'])
    if args.vehicle is not None:
        plant['vehicle'] = args.vehicle
    if args.plant is not None:
        plant['plant'] = args.plant
    if args.hydrodynamic_scale is not None:
        plant['hydrodynamic_scale'] = args.hydrodynamic_scale
    return {**params, 'plant_simulator': plant}


def _experiment_params(args: argparse.Namespace) -> Dict[str, Dict]:
    params = _vehicle_params(args)
    if args.noise == 'shipped':
        params['plant_simulator'].update(shipped_noise(params))
    return params


def _segments(args: argparse.Namespace, params: Dict[str, Dict], matched: Dict[str, Dict]):
    limits = command_limits(matched)
    if args.csv is not None:
        return segments_from_csv(args.csv, args.axes, limits), {'data': str(args.csv)}
    plant_params = params['plant_simulator']
    speeds = args.speeds or params[node_name('steering')].get('model.schedule_speeds', [1.54])
    excitation = Excitation(duration=args.duration, settle=args.settle)
    if args.ros:
        # Imported here: rclpy only for an experiment over the topics.
        from auv_mpc_ros.nodes.identification_node import fly_over_ros
        period = params[node_name('speed')]['control_period']
        segments = fly_over_ros(
            experiment_phases(speeds, args.axes, excitation, period), limits, period,
            args.lockstep or bool(plant_params.get('lockstep', False)), args.namespace,
            args.depth, args.heading, stall_timeout=args.stall_timeout)
        data = f'closed-loop experiment over the ROS topics of {args.namespace}'
    else:
        plant = make_plant(plant_params, params['speed_controller'])
        segments = run_experiment(plant, Autopilot.from_params(matched), speeds, args.axes,
                                  limits, excitation,
                                  depth=30.0 if args.depth is None else args.depth,
                                  heading=0.0 if args.heading is None else args.heading)
        data = 'closed-loop experiment'
    provenance = {'data': data, 'plant': plant_params['plant'],
                  'vehicle': str(plant_params.get('vehicle', 'remus100')),
                  'hydrodynamic_scale': float(plant_params.get('hydrodynamic_scale', 1.0)),
                  'speeds': [float(s) for s in speeds],
                  'dithered_seconds_per_axis': args.duration}
    return segments, provenance


def _figure(fit, axis: str) -> bytes:
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    held = fit.held_out
    names = list(fit.fit)
    figure, axes = pyplot.subplots(len(names), 1, figsize=(8, 1.8 * len(names) + 1),
                                   sharex=True, squeeze=False)
    for k, name in enumerate(names):
        plot = axes[k, 0]
        plot.plot(held['time'], held['measured'][:, k], '.', markersize=2, label='measured')
        plot.plot(held['time'], held['predicted'][:, k], '-', linewidth=1,
                  label=f'model ({held["window"] - 1}-sample windows)')
        plot.set_ylabel(name)
        plot.set_title(f'{name}: fit {fit.fit[name]:.1f} %', fontsize=8)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel('held-out time (s, windows joined)')
    figure.suptitle(f'{axis} at {fit.speed:g} m/s, held-out data')
    figure.tight_layout()
    buffer = io.BytesIO()
    figure.savefig(buffer, format='png', dpi=100)
    pyplot.close(figure)
    return buffer.getvalue()


def _run(args: argparse.Namespace) -> int:
    settings = FitSettings(window=args.window)  # checked before anything is flown
    if not (math.isfinite(args.duration) and args.duration > 0.0):
        raise ValueError('--duration must be a positive number of seconds')
    if not (math.isfinite(args.settle) and args.settle >= 0.0):
        raise ValueError('--settle must be a number of seconds >= 0')
    if args.ros and args.csv is not None:
        raise ValueError('--ros and --csv exclude each other')
    params = _experiment_params(args)
    flown = match_plant(experiment_controllers(params), params['plant_simulator']['plant'])
    segments, provenance = _segments(args, params, flown)
    # The models of the params file's autopilot: one more start of each fit, and its prior.
    fits = identify(segments, settings,
                    lambda axis, speed: AXIS_SPECS[axis].build_model(flown[node_name(axis)],
                                                                     speed))
    provenance['prior'] = (f"the params file's models ({flown[node_name('depth')]['model.source']}"
                           f"), width {settings.prior_width:g} of each row's rate")
    check_fits(fits)
    out = args.out
    models_path = out / MODELS_FILE
    # The vehicle identified, with the params file's own sensor noise.
    overlay = params_document(identified_params(_vehicle_params(args), fits, models_path))
    files = {
        MODELS_FILE: yaml.safe_dump(models_document(fits, provenance), sort_keys=False),
        PARAMS_FILE: '# auv_mpc_identify: the params flown, with the identified models\n'
                     + yaml.safe_dump(overlay),
        'report.txt': report_text(fits) + '\n',
        'report.json': json.dumps({'provenance': provenance, 'axes': {
            axis: [fit_entry(fit) for fit in by_speed.values()]
            for axis, by_speed in fits.items()}}, indent=2),
    }
    figures = {f'{axis}.png': _figure(next(iter(by_speed.values())), axis)
               for axis, by_speed in fits.items()}
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (out / name).write_text(text)
    for name, data in figures.items():
        (out / name).write_bytes(data)
    print(files['report.txt'], end='')
    print(f'wrote {out}/ ({", ".join(list(files) + list(figures))}); fly them with '
          f'--params-file {out / PARAMS_FILE}')
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; return the exit code (0 ok, 1 error)."""
    args = _parser().parse_args(argv)
    try:
        return _run(args)
    except (IdentificationError, OSError, ValueError, KeyError) as error:
        print(f'{PROGRAM}: error: {error}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
