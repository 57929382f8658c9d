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
Benchmark of the survey guidance: the lawnmower in a current, ALOS against plain LOS.

remus100 at 1.54 m/s flies config/missions/lawnmower.yaml (4 lines x 200 m,
50 m apart, at 20 m) in a 0.3 m/s current at 45 deg to the lines, once with
the adaptive LOS law and once with plain LOS.  Targets (ALOS), after the first
30 s of each line: cross-track RMS <= 0.5 m and max <= 1.5 m; turns: overshoot
of the next line <= 5 m and no loop; plain LOS shows the steady offset
Delta tan(beta) that ALOS removes.  A second run starts the same survey from
the surface, 100 m before the first line, to exercise the depth ramp:
|pitch| within the depth MPC's limit, and the fins' reversal rate.

Run: .venv/bin/python bench/bench_survey.py [--current 0.3] [--angle 45] [--out DIR]
"""

import argparse
from dataclasses import replace
import math
from pathlib import Path

from auv_mpc_ros.core.autopilot import node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guidance import crab_equilibrium, cross_current, LosLaw, Waypoint
from auv_mpc_ros.core.guide import guidance_settings
from auv_mpc_ros.core.mission import find_mission_file, load_mission, Mission
from auv_mpc_ros.core.survey import legs_table, run_mission, write_mission
import numpy as np

RMS_TARGET = 0.5
MAX_TARGET = 1.5
OVERSHOOT_TARGET = 5.0
#: A fin move smaller than this (rad) does not count as a reversal.
REVERSAL_THRESHOLD = math.radians(0.5)


def reversals_per_minute(command: np.ndarray, period: float) -> float:
    """Return how often per minute the fin moves change direction (moves > threshold)."""
    moves = np.diff(command)
    moves = moves[np.abs(moves) > REVERSAL_THRESHOLD]
    flips = np.count_nonzero(np.diff(np.sign(moves)) != 0)
    return 60.0 * flips / (command.size * period)


def from_the_surface(mission: Mission, run_in: float) -> Mission:
    """
    Return ``mission`` moved ``run_in`` m on, after a first leg from the surface at the origin.

    The headless vehicle starts at the origin, on the first waypoint's depth: here 0 m.
    """
    first, second = mission.waypoints[:2]
    angle = math.atan2(second.east - first.east, second.north - first.north)
    shift = (run_in * math.cos(angle) - first.north, run_in * math.sin(angle) - first.east)
    moved = tuple(replace(w, north=w.north + shift[0], east=w.east + shift[1])
                  for w in mission.waypoints)
    return Mission(f'{mission.name}-dive', (Waypoint(0.0, 0.0, 0.0, first.speed),) + moved,
                   tuple(line + 1 for line in mission.lines), mission.description)


def check(label: str, value, target: float) -> str:
    """Format ``label value`` with PASS/FAIL against an upper bound."""
    verdict = 'PASS' if value is not None and value <= target else 'FAIL'
    shown = '-' if value is None else f'{value:.3f}'
    return f'  {label:38s} {shown:>8} (target <= {target:g})  {verdict}'


def main() -> None:
    """Fly the benchmark survey with both laws and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--current', type=float, default=0.3, help='current speed (m/s)')
    parser.add_argument('--angle', type=float, default=45.0,
                        help='current direction relative to the first line (deg)')
    parser.add_argument('--out', type=Path, help='write each run (CSV, PNG, metrics) here')
    args = parser.parse_args()
    params = load_params()
    mission = load_mission(find_mission_file('lawnmower.yaml'))
    first, second = mission.waypoints[:2]
    line_angle = math.atan2(second.east - first.east, second.north - first.north)
    direction = line_angle + math.radians(args.angle)
    params['plant_simulator'].update({'current.speed': args.current,
                                      'current.direction': direction})
    settings = guidance_settings(params)
    across = cross_current(args.current * math.cos(direction),
                           args.current * math.sin(direction), line_angle)
    beta = crab_equilibrium(across, first.speed)
    print(f'{mission.description}; current {args.current} m/s at {args.angle:g} deg to the '
          f'lines ({abs(across):.3f} m/s across)')
    print(f'crab angle asin(c/U) = {math.degrees(beta):.2f} deg; plain LOS offset '
          f'Delta tan(beta) = {settings.lookahead * math.tan(abs(beta)):.2f} m '
          f'(Delta = {settings.lookahead:g} m, gamma = {settings.adaptation_gain:g})')
    pitch_max = params[node_name('depth')]['limits.pitch_max']
    runs = [(law, mission) for law in (LosLaw.ALOS, LosLaw.LOS)]
    runs.append((LosLaw.ALOS, from_the_surface(mission, 100.0)))
    for law, flown_mission in runs:
        run = run_mission(flown_mission, 'remus100', params, law=law)
        report = run.report()
        trajectory = run.trajectory
        if args.out is not None:
            write_mission(run, args.out / f'{flown_mission.name}_{law.value}', params)
        lines = report['lines']
        period = trajectory.control_period
        pitch = float(np.abs(trajectory.field('pitch')).max())
        print(f'\n{flown_mission.name} with {law.value}: {trajectory.duration:g} s simulated in '
              f'{trajectory.wall_time:.2f} s')
        print(legs_table(report))
        if law is LosLaw.LOS:  # the comparison: the offset ALOS removes
            offsets = [abs(leg['cross_track_rms']) for leg in report['legs']
                       if leg['line'] and leg['cross_track_rms'] is not None]
            print(f'  plain LOS holds the lines {min(offsets):.2f} .. {max(offsets):.2f} m off '
                  f'(Delta tan(beta) = {settings.lookahead * math.tan(abs(beta)):.2f} m); '
                  f'the targets are for ALOS')
        print(check('cross-track RMS after 30 s (worst line, m)', lines['cross_track_rms'],
                    RMS_TARGET))
        print(check('cross-track max after 30 s (worst line, m)', lines['cross_track_max'],
                    MAX_TARGET))
        print(check('turn overshoot of the next line (m)', lines['overshoot'], OVERSHOOT_TARGET))
        print(check('loops', lines['loops'], 0))
        print(check('max |pitch| (deg)', math.degrees(pitch), math.degrees(pitch_max)))
        rudder, stern = (reversals_per_minute(trajectory.command(axis), period)
                         for axis in ('steering', 'depth'))
        print(f'  mission complete: {report["complete"]}; time '
              f'{sum(leg["time"] or 0.0 for leg in report["legs"]):.1f} s, path '
              f'{sum(leg["path_length"] or 0.0 for leg in report["legs"]):.1f} m; fin reversals '
              f'per minute: rudder {rudder:.1f}, stern plane {stern:.1f}')


if __name__ == '__main__':
    main()
