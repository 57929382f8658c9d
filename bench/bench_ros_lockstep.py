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
How fast the four nodes run in sim-time lockstep: one process (>= 150x) and four (>= 70x).

Usage: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST python bench/bench_ros_lockstep.py
[--duration 100] [--repeat 3]``.  Flies the survey scenario's opening (dive to
30 m) on both plants with :func:`auv_mpc_ros.launcher.fly`, with each in-process
executor, after one short warm-up run (numba compilation, DDS discovery), and
prints the best of ``--repeat`` runs next to the headless simulator on the same
scenario: the flight's real-time factor (from the first instant to the last, as
the launcher's metrics.json counts it, which the target is for) and that of the
whole call (building the nodes with their MPC designs, and tearing them down).
Then ``auv_mpc_launch --processes`` once per plant: the real-time factor from its
metrics.json (from the first logged instant: child start-up excluded) and the
log rows it lost.
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Tuple

from auv_mpc_ros.core.autopilot import node_name
from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import control_steps, run_scenario
from auv_mpc_ros.launcher import EXECUTORS, fly
import rclpy
from rclpy.context import Context

#: Targets (x real time): in one process, and with the nodes as four processes.
TARGET = 150.0
TARGET_PROCESSES = 70.0


def scenario_period() -> float:
    """Control period Ts (s) of the shipped params file."""
    return load_params()[node_name('depth')]['control_period']


def ros_wall_time(scenario, steps: int, plant: str, namespace: str,
                  executor: str) -> Tuple[float, float]:
    """
    Wall seconds of one in-process lockstep run of ``steps`` control instants.

    :return: (the flight alone, as the launcher's real-time factor counts it; the whole
        call, with building the nodes and their MPC designs and tearing them down).
    """
    context = Context()
    rclpy.init(context=context)
    try:
        start = time.perf_counter()
        trajectory = fly(context, default_params_file(), scenario, steps, plant, namespace,
                         executor_kind=executor)
        wall = time.perf_counter() - start
    finally:
        rclpy.shutdown(context=context)
    if trajectory.n_steps != steps:
        raise RuntimeError(f'{plant}: only {trajectory.n_steps} of {steps} instants completed')
    return trajectory.wall_time, wall


def processes_run(plant: str, duration: float) -> tuple:
    """Return (x real time, rows lost) of one ``auv_mpc_launch --processes`` run."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, '-m', 'auv_mpc_ros.launcher', '--processes', '--quiet',
                        '--plant', plant, '--scenario', 'survey', '--duration', str(duration),
                        '--namespace', f'/bench_processes_{plant}', '--out', out],
                       check=True, capture_output=True, timeout=600)
        report = json.loads((Path(out) / 'metrics.json').read_text()) \
            if (Path(out) / 'metrics.json').exists() else None
        table = (Path(out) / 'trajectory.csv').read_text().splitlines()[1:]
        lost = sum(1 for row in table if row.split(',')[1] == 'nan')
        return (report['real_time_factor'] if report else float('nan')), lost


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--duration', type=float, default=100.0, help='vehicle seconds')
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'{"plant":10s} {"executor":9s} {"flight":>8s} {"x real time":>12s} '
          f'{"with build":>11s} {"headless":>9s}')
    for plant in ('linear', 'remus100'):
        scenario = load_scenario('survey', plant)
        steps = control_steps(args.duration, scenario_period())
        headless = run_scenario(scenario, plant, duration=args.duration)
        for executor in EXECUTORS:
            ros_wall_time(scenario, 10, plant, f'/bench_{plant}_warmup', executor)
            flight, whole = min(
                ros_wall_time(scenario, steps, plant, f'/bench_{plant}_{i}', executor)
                for i in range(args.repeat))
            verdict = 'ok' if args.duration / flight >= TARGET else f'below {TARGET:.0f}x'
            print(f'{plant:10s} {executor:9s} {flight:6.2f} s {args.duration / flight:11.1f}x '
                  f'{args.duration / whole:10.1f}x {headless.real_time_factor:8.0f}x  '
                  f'({verdict})')
    for plant in ('linear', 'remus100'):
        factor, lost = processes_run(plant, args.duration)
        verdict = 'ok' if factor >= TARGET_PROCESSES else f'below {TARGET_PROCESSES:.0f}x'
        print(f'{plant:10s} {"processes":9s} {"":8s} {factor:11.1f}x {"":9s}  ({verdict}; '
              f'{lost} log rows lost)')


if __name__ == '__main__':
    main()
