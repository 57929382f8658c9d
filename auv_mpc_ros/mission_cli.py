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
``auv_mpc_sim --mission FILE``: fly a survey mission headless and write its outputs.

Example: ``auv_mpc_sim --mission lawnmower.yaml --out runs/survey/`` writes
``trajectory.csv``, ``guidance.csv``, the axis figures, ``track.png``,
``depth_profile.png`` and ``metrics.json`` (with the per-leg figures).
"""

import argparse
from pathlib import Path
import sys
from typing import Any, Callable, Mapping, TextIO

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.autopilot_cache import cached_autopilot
from auv_mpc_ros.core.guidance import LosLaw
from auv_mpc_ros.core.metrics import metrics_table, params_limits, trajectory_metrics
from auv_mpc_ros.core.mission import find_mission_file, load_mission
from auv_mpc_ros.core.run_files import check_writable
from auv_mpc_ros.core.simulation import control_steps
from auv_mpc_ros.core.survey import legs_table, run_mission, write_mission

#: ``--law`` choices.
LAWS = tuple(law.value for law in LosLaw)


def add_arguments(source: Any, parser: argparse.ArgumentParser) -> None:
    """Add ``--mission`` to ``source`` (the group of run sources) and ``--law`` to ``parser``."""
    source.add_argument('--mission', help='mission file (YAML or CSV of waypoints; a name '
                        'from config/missions/ also works, e.g. lawnmower.yaml)')
    parser.add_argument('--law', choices=LAWS, help='with --mission: guidance law, alos '
                        '(adaptive, current-compensating) or los (plain); default guidance.law')


def run(args: argparse.Namespace, params: Mapping[str, Mapping[str, Any]], plant_name: str,
        progress_bar: Callable[[TextIO, str], Callable[[int, int], None]]) -> int:
    """
    Fly ``args.mission`` on ``plant_name``, write the outputs, print a summary; return 0.

    :param progress_bar: builds the progress callback from (stream, label), used
        as ``args.progress`` says (auto: on a terminal).
    """
    mission = load_mission(find_mission_file(args.mission))
    shown = {'auto': sys.stderr.isatty(), 'always': True, 'never': False}[args.progress]
    progress = progress_bar(sys.stderr, f'{mission.name} on {plant_name}') if shown else None
    law = None if args.law is None else LosLaw(args.law)
    if args.duration is not None:  # before any file is made
        control_steps(args.duration, params[node_name(AXES[0])]['control_period'])
    out = check_writable(args.out if args.out is not None
                         else Path('runs') / f'{mission.name}_{plant_name}')
    flown = run_mission(mission, plant_name, params, law=law, duration=args.duration,
                        seed=args.seed, progress=progress, build_autopilot=cached_autopilot)
    report = write_mission(flown, out, params, plots=not args.no_plots)
    trajectory = flown.trajectory
    print(f'{mission.name} on {plant_name}: {trajectory.duration:g} s simulated in '
          f'{trajectory.wall_time:.3f} s ({trajectory.real_time_factor:.0f}x real time); '
          f'wrote {out}/')
    print(metrics_table(trajectory_metrics(trajectory, params_limits(params))))
    print(legs_table(report['mission']))
    return 0
