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
Start-up of one ``auv_mpc_sim`` run: the whole process, as a user starts it.

Runs the installed console script ``auv_mpc_sim --scenario survey --no-plots``
(a 300 s survey on remus100) ``--runs`` times and prints the best and the
median wall time and CPU time of the whole process (target: <= 0.8 s wall), with
the load average, and the real-time factor each run printed (its loop only).
``--cold`` gives every run an empty autopilot cache (core/autopilot_cache.py);
numba's cache is warmed by one run first in either case.  Reinstall the package
(``bash .ci/venv.sh``) before measuring a change.  Asserts nothing.

Run: .venv/bin/python bench/bench_startup.py [--runs 7] [--cold]
"""

import argparse
import os
from pathlib import Path
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

TARGET = 0.8  # s, whole process
COMMAND = ['--scenario', 'survey', '--no-plots']


def run_once(executable: Path, out: Path, cache: Path):
    """Run the survey once; return (wall s, CPU s, real-time factor printed)."""
    environment = {**os.environ, 'AUV_MPC_ROS_CACHE': str(cache)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    process = subprocess.run([str(executable), *COMMAND, '--out', str(out)],
                             capture_output=True, text=True, env=environment, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    factor = float(re.search(r'\((\d+)x real time\)', process.stdout).group(1))
    return wall, cpu, factor


def main() -> None:
    """Print the start-up figures of the survey run."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=7)
    parser.add_argument('--cold', action='store_true',
                        help='an empty autopilot cache for every run')
    args = parser.parse_args()
    executable = Path(sys.executable).parent / 'auv_mpc_sim'
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        run_once(executable, scratch / 'out', scratch / 'warm')  # numba's and our cache
        load = os.getloadavg()
        runs = [run_once(executable, scratch / 'out',
                         scratch / (f'cold{index}' if args.cold else 'warm'))
                for index in range(args.runs)]
    walls, cpus, factors = zip(*runs)
    print(f'auv_mpc_sim {" ".join(COMMAND)}: {args.runs} runs, '
          f'{"cold" if args.cold else "warm"} autopilot cache, '
          f'load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (2 cores)')
    print(f'  whole process wall: best {min(walls):.3f} s, median {statistics.median(walls):.3f} s'
          f' (target <= {TARGET} s)')
    print(f'  whole process CPU:  best {min(cpus):.3f} s, median {statistics.median(cpus):.3f} s')
    print(f'  real-time factor of the loop: median {statistics.median(factors):.0f}x')


if __name__ == '__main__':
    main()
