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
Benchmark of the headless closed loop, and the 100 m depth step against its targets.

1. Speed: the survey schedule run for 1000 s of vehicle time with all three
   MPCs, on ``remus100`` and on ``linear`` (best of ``--repeats`` after a
   warm-up run), reported as x real time with a split of the time per control
   step into plant (step + measure, timed by replaying the logged commands),
   controllers (their own solve times), and the rest (autopilot wrapper and
   the simulate loop with its logging; the loop alone is timed with a frozen
   plant and a constant autopilot).  Target: >= 2000x on remus100.
2. Depth: the ``paper-depth`` scenario (100 m step at 1.54 m/s, |theta| <= 20 deg
   in the depth MPC) on ``remus100``.  Targets: 2 % settling <= 1.10 x 191.1 s,
   overshoot <= 0.5 m, |stern plane| <= 0.237 rad (13.6 deg).

Run: .venv/bin/python bench/bench_closed_loop.py [--repeats 3] [--duration 1000]
"""

import argparse
import math
import time

from auv_mpc_ros.core.autopilot import AXES
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import run_scenario, simulate, start_state
from auv_mpc_ros.core.vehicle import Commands, VehicleState
import numpy as np

#: Largest |pitch| (deg) of the dive: the 20 deg limit, held on the nonlinear vehicle (issue 8).
PITCH_TARGET = 20.1
#: 100 m at 1.54 m/s with |theta| <= 20 deg, two pitch transitions (vehicle_facts.md).
DEPTH_BOUND = 191.1
SETTLING_TARGET = 1.10 * DEPTH_BOUND
OVERSHOOT_TARGET = 0.5
FIN_MAX = 0.237
SPEED_TARGET = 2000.0


class FrozenPlant:
    """A plant that never moves: isolates the cost of the simulate loop itself."""

    dt = 0.2
    time = 0.0

    def __init__(self):
        self.state = VehicleState(u=1.54)

    def reset(self, initial):
        self.state = initial

    def measure(self):
        return self.state

    def step(self, commands, duration):
        return self.state


class ConstantAutopilot:
    """An autopilot that returns the same commands and results at no cost."""

    control_period = 0.2

    def __init__(self):
        result = StepResult(0.0, StepStatus.UNCONSTRAINED)
        self._output = (Commands(), {axis: result for axis in AXES})

    def reset(self):
        pass

    def step(self, state, setpoints):
        return self._output


def plant_time(params, plant_name, trajectory):
    """Wall time (s) of replaying the logged commands on a fresh plant (step + measure)."""
    plant_params = dict(params['plant_simulator'], plant=plant_name)
    plant = make_plant(plant_params, params['speed_controller'])
    plant.reset(start_state(plant, trajectory.scenario))
    commands = [Commands(*row) for row in trajectory.commands.tolist()]
    period = trajectory.control_period
    start = time.perf_counter()
    for command in commands:
        plant.measure()
        plant.step(command, period)
    return time.perf_counter() - start


def speed(params, plant_name, duration, repeats):
    """Print x real time and the per-step split for one plant; return the x real time."""
    scenario = load_scenario('survey', plant_name)
    run_scenario(scenario, plant_name, params, duration=20.0)
    runs = [run_scenario(scenario, plant_name, params, duration=duration)
            for _ in range(repeats)]
    best = min(runs, key=lambda run: run.wall_time)
    n = best.n_steps
    per_step = best.wall_time / n * 1e6
    plant = min(plant_time(params, plant_name, best) for _ in range(repeats)) / n * 1e6
    solve = best.solve_time.sum(axis=0) / n * 1e6
    loop = min(simulate(FrozenPlant(), ConstantAutopilot(), scenario, duration=duration).wall_time
               for _ in range(repeats)) / n * 1e6
    rest = per_step - plant - solve.sum()
    print(f'{plant_name:9s} {duration:6.0f} s in {best.wall_time:6.3f} s = '
          f'{best.real_time_factor:6.0f}x real time | per control step {per_step:6.1f} us: '
          f'plant {plant:5.1f}, controllers {solve.sum():5.1f} '
          f'({", ".join(f"{axis} {t:.1f}" for axis, t in zip(AXES, solve))}), '
          f'autopilot wrapper + loop {rest:5.1f} (loop alone {loop:4.1f})')
    return best.real_time_factor


def verdict(ok):
    """PASS or FAIL."""
    return 'PASS' if ok else 'FAIL'


def depth_step(params):
    """Print the 100 m depth step on remus100 against the targets; return True if all pass."""
    trajectory = run_scenario('paper-depth', 'remus100', params)
    depth = trajectory_metrics(trajectory, params_limits(params))['depth']
    settle = depth.settling_time if depth.settling_time is not None else math.inf
    stern_command = float(np.max(np.abs(trajectory.command('depth'))))
    stern_actual = float(np.max(np.abs(trajectory.field('stern_plane'))))
    pitch = math.degrees(depth.state_peak)
    checks = [
        (f'2 % settling time {settle:.1f} s (target <= {SETTLING_TARGET:.1f} s = 1.10 x '
         f'{DEPTH_BOUND} s)', settle <= SETTLING_TARGET),
        (f'overshoot {depth.overshoot:.3f} m (target <= {OVERSHOOT_TARGET} m)',
         depth.overshoot <= OVERSHOOT_TARGET),
        (f'max |stern plane| command {stern_command:.4f} rad, actual {stern_actual:.4f} rad '
         f'(limit {FIN_MAX} rad)', max(stern_command, stern_actual) <= FIN_MAX + 1e-9),
        (f'max |pitch| {pitch:.2f} deg over the run (target <= {PITCH_TARGET} deg: the '
         f'20 deg limit held, flown at it)', pitch <= PITCH_TARGET),
    ]
    print('100 m depth step on remus100 at 1.54 m/s (paper-depth, 300 s):')
    for text, ok in checks:
        print(f'  {verdict(ok)}  {text}')
    return all(ok for _, ok in checks)


def main():
    """Run both benchmarks and print the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--duration', type=float, default=1000.0,
                        help='vehicle time (s) of the speed runs')
    args = parser.parse_args()
    params = load_params()
    print(f'Headless closed loop, survey schedule, 3 MPCs, best of {args.repeats}:')
    factor = speed(params, 'remus100', args.duration, args.repeats)
    speed(params, 'linear', args.duration, args.repeats)
    print(f'  {verdict(factor >= SPEED_TARGET)}  remus100 {factor:.0f}x real time '
          f'(target >= {SPEED_TARGET:.0f}x)')
    depth_step(params)


if __name__ == '__main__':
    main()
