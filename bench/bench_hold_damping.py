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
Least damping of the steering designs on the scale 0.8 / 1.0 / 1.2 vehicles (session 4).

For each schedule speed and hydrodynamic_scale: the least damping ratio of the
sampled loop (core/loop_analysis.py: the linearised remus100 with its servo, the
axis' Kalman filter, the MPC's law and, for the filtered hold, the command filter)
of the acquiring design and of the filtered hold design; negative: unstable.
``--time-constant`` and ``--input-rate-weight`` replace ``mpc.hold.command_time_constant``
and ``mpc.hold.input_rate_weight`` (the table of docs/control.md, "The heading hold on
the scale 0.8-1.2 vehicles").

Run: .venv/bin/python bench/bench_hold_damping.py [--time-constant 1.0]
     [--input-rate-weight 100]
"""

import argparse

from auv_mpc_ros.core.autopilot import build_axis_controller, match_plant, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.loop_analysis import closed_loop_matrix, least_damping, scaled_vehicle

SCALES = (0.8, 1.0, 1.2)


def damping_rows(steering, plant_params):
    """Return one row per schedule speed: the least damping per design and scale."""
    axis = build_axis_controller('steering', steering)
    command_filter, filtered = axis.filtered_hold
    rows = []
    for speed, acquiring in axis.schedule.items():
        row = [f'{speed:.2f}']
        for scale in SCALES:
            vehicle = scaled_vehicle(plant_params, 'steering', scale, speed,
                                     steering['model.actuator_time_constant'])
            for design, lag in ((acquiring, None), (filtered[speed], command_filter)):
                loop = closed_loop_matrix(vehicle, design, axis.estimator, lag)
                row.append(f'{least_damping(loop, design.settings.sample_time):.2f}')
        rows.append(row)
    return rows


def main():
    """Print the least damping table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--time-constant', type=float, help='mpc.hold.command_time_constant (s)')
    parser.add_argument('--input-rate-weight', type=float, help='mpc.hold.input_rate_weight')
    args = parser.parse_args()
    params = match_plant(load_params(), 'remus100')
    steering = dict(params[node_name('steering')])
    if args.time_constant is not None:
        steering['mpc.hold.command_time_constant'] = args.time_constant
    if args.input_rate_weight is not None:
        steering['mpc.hold.input_rate_weight'] = args.input_rate_weight
    print(f"command filter {steering['mpc.hold.command_time_constant']} s, hold R_L "
          f"{steering['mpc.hold.input_rate_weight']}: least damping ratio, "
          'acquiring / filtered hold design')
    header = ['u m/s'] + [f'{name} x{scale}' for scale in SCALES
                          for name in ('acq', 'filt')]
    rows = [header] + damping_rows(steering, params['plant_simulator'])
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    for r in rows:
        print('  '.join(cell.rjust(w) for cell, w in zip(r, widths)))


if __name__ == '__main__':
    main()
