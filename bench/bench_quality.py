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
Autopilot quality on remus100 and its variants (issue 8): one table.

The survey and the 100 m dive on remus100, hydrodynamic_scale 0.8 and 1.2, the
"other REMUS-100" (vehicle remus100-nomunk) and that vehicle in a 0.3 m/s current
at 90 deg to the track.  Columns: depth settling (2 %, s), its bound (the time to
descend into the 2 % band at the steepest steady descent the vehicle can hold, at
the 20 deg pitch limit or at full stern plane: core/dive_bound.py), depth overshoot (m),
max |pitch| (deg), stern-plane reversals in the dive's pitch-over / around its
level-off and over the whole run, rudder reversals (turning points of a command
that swing back more than 1 % of the fin range), QP fallbacks (depth), heading
excursion while holding (deg), speed overshoot (%).  The last variant is remus100 with
the campaigns' sensor noise (seed 0).  A dive is flown for 1.25x its
bound if the scenario is shorter (the other REMUS-100 descends at 0.21 m/s).
A second table flies remus100 with that noise for the seeds 1-5: fin and thrust
reversals, travel (total variation, rad) and the stern plane's rms while holding
(deg, the last 50 s of the run), settling and max |pitch|.
Run: python3 bench/bench_quality.py
"""

import math

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.dive_bound import steepest_descent
from auv_mpc_ros.core.metrics import params_limits, REVERSAL_DEAD_BAND, trajectory_metrics
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.signal_metrics import manoeuvre_reversals, reversals, total_variation
from auv_mpc_ros.core.simulation import run_scenario
import numpy as np

CURRENT = {'current.speed': 0.3, 'current.direction': math.pi / 2}
#: The sensor noise of the campaigns (config/campaigns/survey_robustness.yaml), equal to the
#: estimators' measurement_std.
NOISE = {'noise.position_std': 0.02, 'noise.angle_std': 0.002,
         'noise.linear_velocity_std': 0.01, 'noise.angular_velocity_std': 0.002}
VARIANTS = {
    'remus100': {},
    'remus100 current': CURRENT,
    'scale 0.8': {'hydrodynamic_scale': 0.8},
    'scale 1.2': {'hydrodynamic_scale': 1.2},
    'nomunk': {'vehicle': 'remus100-nomunk'},
    'nomunk current': dict(CURRENT, vehicle='remus100-nomunk'),
    'remus100 noise': NOISE,
}
SCENARIOS = ('paper-depth', 'survey')
NOISE_SEEDS = (1, 2, 3, 4, 5)
#: s at the end of a run over which the stern plane's rms while holding is taken.
HOLD_WINDOW = 50.0


def _heading_excursion(trajectory):
    error = np.angle(np.exp(1j * (trajectory.setpoint('steering')
                                  - trajectory.output('steering'))))
    setpoint = trajectory.setpoint('steering')
    starts = np.concatenate([[0], np.flatnonzero(np.diff(setpoint)) + 1, [setpoint.size]])
    worst = 0.0
    for begin, end in zip(starts[:-1], starts[1:]):
        inside = np.flatnonzero(np.abs(error[begin:end]) <= 0.02 * max(
            1.0, abs(setpoint[begin] - setpoint[begin - 1]) if begin else 1.0))
        if inside.size:
            worst = max(worst, float(np.abs(error[begin + inside[0]:end]).max()))
    return math.degrees(worst)


def settling_bound(scenario, params):
    """Return the dive's bound (s): into the 2 % band at the steepest steady descent."""
    flown = load_scenario(scenario, 'remus100')
    depth = flown.schedule.axis('depth').values[-1] - flown.initial.depth
    descent = steepest_descent(make_plant(params['plant_simulator']), flown.initial.speed,
                               params['depth_controller']['limits.pitch_max'],
                               params['depth_controller']['limits.input_max'])
    return descent.time_bound(0.98 * depth), flown.duration


def row(scenario, plant_params):
    """Fly one scenario on one variant; return the table cells."""
    params = load_params()
    params['plant_simulator'].update(plant_params)
    try:
        bound, duration = settling_bound(scenario, params)
        trajectory = run_scenario(scenario, params=params, duration=max(
            duration, 0.2 * math.ceil(1.25 * bound / 0.2)))
    except (ValueError, KeyError, RuntimeError) as error:
        return [f'failed: {error}'[:60]]
    metrics = trajectory_metrics(trajectory, params_limits(params))
    depth, speed = metrics['depth'], metrics['speed']
    band = REVERSAL_DEAD_BAND * 2.0 * params['depth_controller']['limits.input_max']
    return [
        '-' if depth.settling_time is None else f'{depth.settling_time:.1f}',
        f'{bound:.1f}',
        f'{depth.overshoot:.2f}' if depth.overshoot is not None else '-',
        f'{math.degrees(np.abs(trajectory.field("pitch")).max()):.2f}',
        '{}/{}'.format(*manoeuvre_reversals(
            trajectory.time, trajectory.command('depth'), trajectory.setpoint('depth'),
            trajectory.output('depth'), band)),
        str(reversals(trajectory.command('depth'), band)),
        str(reversals(trajectory.command('steering'), band)),
        str(int(np.count_nonzero(trajectory.status[:, 2] == 2))),
        f'{_heading_excursion(trajectory):.2f}',
        '-' if speed.overshoot_percent is None else f'{speed.overshoot_percent:.1f}',
    ]


def noise_row(scenario, seed):
    """Fly one scenario on remus100 with the sensor noise of ``seed``; return the cells."""
    params = load_params()
    params['plant_simulator'].update(NOISE)
    bound, duration = settling_bound(scenario, params)
    trajectory = run_scenario(scenario, params=params, seed=seed, duration=max(
        duration, 0.2 * math.ceil(1.25 * bound / 0.2)))
    depth = trajectory_metrics(trajectory, params_limits(params))['depth']
    fin_band = REVERSAL_DEAD_BAND * 2.0 * params['depth_controller']['limits.input_max']
    speed = params['speed_controller']
    thrust_band = REVERSAL_DEAD_BAND * (speed['limits.input_max'] - speed['limits.input_min'])
    stern_plane, rudder = trajectory.command('depth'), trajectory.command('steering')
    holding = trajectory.time >= trajectory.time[-1] - HOLD_WINDOW
    return [
        str(seed), '-' if depth.settling_time is None else f'{depth.settling_time:.1f}',
        f'{math.degrees(np.abs(trajectory.field("pitch")).max()):.2f}',
        '{}/{}'.format(*manoeuvre_reversals(
            trajectory.time, stern_plane, trajectory.setpoint('depth'),
            trajectory.output('depth'), fin_band)),
        str(reversals(stern_plane, fin_band)), str(reversals(rudder, fin_band)),
        str(reversals(trajectory.command('speed'), thrust_band)),
        f'{total_variation(stern_plane):.2f}', f'{total_variation(rudder):.2f}',
        f'{math.degrees(np.std(stern_plane[holding])):.3f}',
    ]


def _print_table(rows):
    widths = [max(len(r[i]) if i < len(r) else 0 for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print('  '.join(cell.rjust(w) for cell, w in zip(r, widths)))


def main():
    """Print the quality table and the sensor-noise table."""
    header = ['scenario', 'variant', 'settle s', 'bound s', 'over m', 'max|pitch|',
              'rev dive/lvl', 'rev sp', 'rev rud', 'fallback', 'hdg exc', 'speed os%']
    _print_table([header] + [[scenario, name] + row(scenario, plant)
                             for scenario in SCENARIOS for name, plant in VARIANTS.items()])
    print()
    header = ['scenario', 'seed', 'settle s', 'max|pitch|', 'rev dive/lvl', 'rev sp',
              'rev rud', 'rev thrust', 'travel sp', 'travel rud', 'sp rms hold']
    _print_table([header] + [[scenario] + noise_row(scenario, seed)
                             for scenario in SCENARIOS for seed in NOISE_SEEDS])


if __name__ == '__main__':
    main()
