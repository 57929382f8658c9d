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
Throughput of the plants: integration steps per second and times real time.

Each plant flies 1000 s of vehicle time in calls of 0.2 s (the control period,
as the closed loop calls it) with slowly varying commands, after one warm-up
call that loads or compiles the numba code.  Prints a table; asserts nothing.
The installed package flies the kernels built ahead of time; ``AUV_MPC_ROS_JIT=1``
compares numba's JIT (core/kernels.py).

Run: .venv/bin/python bench/bench_plant.py
"""

import math
import time

from auv_mpc_ros.core.kernels import COMPILED_BY
from auv_mpc_ros.core.linear_plant import LinearPlant
from auv_mpc_ros.core.remus100 import Remus100Plant
from auv_mpc_ros.core.vehicle import Commands, VehicleState

VEHICLE_TIME = 1000.0
CALL = 0.2
REPEATS = 5


def fly(plant, calls: int) -> float:
    """Fly ``calls`` steps of CALL seconds from trim; return the best wall time (s)."""
    trim = plant.trim_thrust(1.54)
    commands = [Commands(thrust=trim, rudder=0.02 * math.sin(0.01 * k),
                         stern_plane=0.01 * math.cos(0.013 * k)) for k in range(calls)]
    best = math.inf
    for _ in range(REPEATS):
        plant.reset(VehicleState(u=1.54, thrust=trim))
        start = time.perf_counter()
        for command in commands:
            plant.step(command, CALL)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    """Print steps/s and the real-time factor of each plant."""
    calls = round(VEHICLE_TIME / CALL)
    print(f'{VEHICLE_TIME:.0f} s of vehicle time in {calls} calls of {CALL} s, '
          f'best of {REPEATS}; kernels compiled {COMPILED_BY}')
    print(f'{"plant":10} {"dt (s)":>7} {"steps":>8} {"wall (s)":>9} {"steps/s":>12} '
          f'{"x real time":>12} {"us/call":>8}')
    for name, plant in (('remus100', Remus100Plant()), ('linear', LinearPlant())):
        fly(plant, 1)
        wall = fly(plant, calls)
        steps = round(VEHICLE_TIME / plant.dt)
        print(f'{name:10} {plant.dt:7.3f} {steps:8d} {wall:9.4f} {steps / wall:12.3e} '
              f'{VEHICLE_TIME / wall:12.0f} {1e6 * wall / calls:8.1f}')


if __name__ == '__main__':
    main()
