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
How fast the four nodes run in one process in sim-time lockstep (target >= 50x real time).

Usage: ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST python bench/bench_ros_lockstep.py
[--duration 100] [--repeat 3]``.  Flies the survey scenario's opening (dive to
30 m) on both plants with :func:`auv_mpc_ros.launcher.fly`, with each in-process
executor, after one short warm-up run (numba compilation, DDS discovery), and
prints the best of ``--repeat`` runs (node construction included) next to the
headless simulator on the same scenario.
"""

import argparse
import os
import time

from auv_mpc_ros.core.autopilot import node_name
from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import control_steps, run_scenario
from auv_mpc_ros.launcher import EXECUTORS, fly
import rclpy
from rclpy.context import Context

TARGET = 50.0


def scenario_period() -> float:
    """Control period Ts (s) of the shipped params file."""
    return load_params()[node_name('depth')]['control_period']


def ros_wall_time(scenario, steps: int, plant: str, namespace: str, executor: str) -> float:
    """Wall seconds of one in-process lockstep run of ``steps`` control instants."""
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
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--duration', type=float, default=100.0, help='vehicle seconds')
    parser.add_argument('--repeat', type=int, default=3)
    args = parser.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'{"plant":10s} {"executor":9s} {"wall":>8s} {"x real time":>12s} {"headless":>9s}')
    for plant in ('linear', 'remus100'):
        scenario = load_scenario('survey', plant)
        steps = control_steps(args.duration, scenario_period())
        headless = run_scenario(scenario, plant, duration=args.duration)
        for executor in EXECUTORS:
            ros_wall_time(scenario, 10, plant, f'/bench_{plant}_warmup', executor)
            wall = min(ros_wall_time(scenario, steps, plant, f'/bench_{plant}_{i}', executor)
                       for i in range(args.repeat))
            verdict = 'ok' if args.duration / wall >= TARGET else f'below {TARGET:.0f}x'
            print(f'{plant:10s} {executor:9s} {wall:6.2f} s {args.duration / wall:11.1f}x '
                  f'{headless.real_time_factor:8.0f}x  ({verdict})')


if __name__ == '__main__':
    main()
