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
``auv_mpc_sim``: run a scenario headless and write the trajectory, figures and metrics.

Example: ``auv_mpc_sim --scenario paper-depth --plant remus100 --out runs/depth/``
writes ``trajectory.csv``, ``speed.png``, ``steering.png``, ``depth.png`` and
``metrics.json`` into ``runs/depth/`` and prints the metrics table.
"""

import argparse
from pathlib import Path
import sys
from typing import Optional, Sequence, TextIO

from auv_mpc_ros import mission_cli
from auv_mpc_ros.core.autopilot import AXES, match_plant, node_name
from auv_mpc_ros.core.autopilot_cache import cached_autopilot
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.metrics import metrics_table, params_limits, run_report, trajectory_metrics
from auv_mpc_ros.core.plant_base import PlantDivergedError
from auv_mpc_ros.core.plants import PLANTS
from auv_mpc_ros.core.plotting import plot_trajectory, write_csv
from auv_mpc_ros.core.run_files import check_writable, write_json
from auv_mpc_ros.core.scenarios import (
    custom_scenario, load_scenario, load_scenario_table, scenario_from_dict, SETPOINT_NAMES)
from auv_mpc_ros.core.setpoint_range import check_setpoints
from auv_mpc_ros.core.simulation import build_closed_loop, control_steps, simulate
from auv_mpc_ros.core.vehicle import Setpoints
from auv_mpc_ros.entry_points import run_command, USER_ERRORS

PROGRAM = 'auv_mpc_sim'
BAR_WIDTH = 40


class ProgressBar:
    """A one-line text progress bar redrawn in place with carriage returns."""

    def __init__(self, stream: TextIO, label: str):
        """Draw on ``stream`` with ``label`` in front."""
        self._stream = stream
        self._label = label

    def __call__(self, done: int, total: int) -> None:
        """Redraw for ``done`` of ``total`` control steps; end the line when complete."""
        filled = BAR_WIDTH * done // total
        self._stream.write(f'\r{self._label} [{"#" * filled}{"." * (BAR_WIDTH - filled)}] '
                           f'{100 * done // total:3d}%')
        if done == total:
            self._stream.write('\n')
        self._stream.flush()


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROGRAM,
        description='Fly the virtual AUV headless with the three MPCs over a scenario; write '
                    'trajectory.csv, one PNG per axis and metrics.json, and print the metrics.')
    source = parser.add_mutually_exclusive_group()
    source.add_argument('--scenario', help='scenario name from config/scenarios.yaml '
                        '(see --list)')
    source.add_argument('--schedule', type=Path,
                        help='custom set-point schedule, CSV or YAML rows of time (s), speed '
                             '(m/s), heading (rad), depth (m)')
    source.add_argument('--list', action='store_true', help='list the scenarios and exit')
    mission_cli.add_arguments(source, parser)
    parser.add_argument('--plant', help=f'plant model, one of {sorted(PLANTS)} (default: '
                        'plant_simulator.plant of the params file)')
    parser.add_argument('--out', type=Path, help='output directory (default: '
                        'runs/<scenario>_<plant>)')
    parser.add_argument('--duration', type=float, help='run length in s (default: the '
                        "scenario's for the plant; schedules: last change + 120 s)")
    parser.add_argument('--seed', type=int, help='sensor-noise seed (default: '
                        'plant_simulator.seed)')
    parser.add_argument('--params-file', help='ROS 2 params file (default: config/auv_mpc.yaml)')
    parser.add_argument('--scenarios-file', help='scenario file (default: '
                        'config/scenarios.yaml beside the params file)')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG figures')
    parser.add_argument('--bag', type=Path, help='also write the run as a rosbag2 MCAP bag '
                        'in this new folder (needs rclpy)')
    parser.add_argument('--progress', choices=('auto', 'always', 'never'), default='auto',
                        help='progress bar on stderr (auto: only on a terminal)')
    return parser


def _list_scenarios(path: Optional[str]) -> str:
    table = load_scenario_table(path)
    lines = []
    for name, data in table.items():
        durations = {plant: scenario_from_dict(name, data, plant).duration
                     for plant in sorted(PLANTS)}
        timing = ', '.join(f'{plant} {duration:g} s' for plant, duration in durations.items())
        lines.append(f'{name:20s} {data.get("description", "")} [{timing}]')
    return '\n'.join(lines)


def _run(args: argparse.Namespace) -> int:
    if args.list:
        print(_list_scenarios(args.scenarios_file))
        return 0
    if args.scenario is None and args.schedule is None and args.mission is None:
        raise ValueError('give --scenario NAME, --schedule FILE, --mission FILE or --list')
    params = load_params(args.params_file)
    plant_name = args.plant or params['plant_simulator'].get('plant', 'remus100')
    if plant_name not in PLANTS:
        raise ValueError(f'unknown plant {plant_name!r}; valid choices: {sorted(PLANTS)}')
    if args.mission is not None:
        return mission_cli.run(args, params, plant_name, ProgressBar)
    if args.schedule is not None:
        plant_params = params['plant_simulator']
        initial = Setpoints(**{name: float(plant_params.get(f'initial.{name}', 0.0))
                               for name in SETPOINT_NAMES})
        scenario = custom_scenario(args.schedule, initial, args.duration)
    else:
        scenario = load_scenario(args.scenario, plant_name, args.scenarios_file)
    check_setpoints({name: scenario.schedule.axis(name).values for name in SETPOINT_NAMES},
                    params, str(args.schedule or f'scenario {scenario.name}'))
    control_steps(args.duration or scenario.duration,
                  params[node_name(AXES[0])]['control_period'])  # before any file is made
    if args.bag is not None and args.bag.exists() and any(args.bag.iterdir()):
        raise ValueError(f'--bag {args.bag}: already exists; give a new folder')
    out = check_writable(args.out if args.out is not None
                         else Path('runs') / f'{scenario.name}_{plant_name}')
    show_progress = {'auto': sys.stderr.isatty(), 'always': True, 'never': False}[args.progress]
    progress = ProgressBar(sys.stderr, f'{scenario.name} on {plant_name}') \
        if show_progress else None
    plant, autopilot, _ = build_closed_loop(params, plant_name, args.seed,
                                            build_autopilot=cached_autopilot)
    trajectory = simulate(plant, autopilot, scenario, duration=args.duration,
                          plant_name=plant_name, progress=progress)
    limits = params_limits(match_plant(params, plant_name))  # the limits flown (the vehicle's)
    metrics = trajectory_metrics(trajectory, limits)
    write_csv(trajectory, out / 'trajectory.csv')
    if not args.no_plots:
        plot_trajectory(trajectory, out, limits)
    write_json(out / 'metrics.json', run_report(trajectory, metrics))
    if args.bag is not None:
        from auv_mpc_ros.bag import write_trajectory_bag  # ROS only when asked for
        messages = write_trajectory_bag(trajectory, args.bag)
        print(f'wrote {messages} messages to the bag {args.bag}/')
    print(f'{scenario.name} on {plant_name}: {trajectory.duration:g} s simulated in '
          f'{trajectory.wall_time:.3f} s ({trajectory.real_time_factor:.0f}x real time); '
          f'wrote {out}/')
    print(metrics_table(metrics))
    return 0


#: The user errors of a run: bad input (2) or a plant that diverged (1).
ERRORS = {**USER_ERRORS, MemoryError: (2, 'out of memory; give a shorter --duration'),
          PlantDivergedError: (1, 'the closed loop diverged: ')}


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; return the exit code (0 ok, 1 plant diverged, 2 bad input)."""
    args = _parser().parse_args(argv)
    return run_command(PROGRAM, lambda: _run(args), ERRORS)


if __name__ == '__main__':
    sys.exit(main())
