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
The launcher's ``--processes`` mode: each node a child process, over DDS on loopback.

The mission runs in the launcher and logs the run from the topics.
"""

import os
import signal
import subprocess
import sys
import time
from typing import List, Sequence

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.launcher.composition import node_overrides
from auv_mpc_ros.launcher.mission import Mission
from auv_mpc_ros.launcher.run import Run, spin
from auv_mpc_ros.nodes.params import PLANT_NODE
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

#: Seconds a child process gets to exit after SIGINT before it is killed.
CHILD_GRACE = 10.0
#: Module (and argument) that runs each node as a child process.
CHILD_COMMANDS = {PLANT_NODE: ['auv_mpc_ros.nodes.plant_simulator'],
                  **{node_name(axis): ['auv_mpc_ros.nodes.controller_node', axis]
                     for axis in AXES}}


def child_command(name: str, run: Run, params_file: os.PathLike) -> List[str]:
    """Return the command line of the child process that runs node ``name``."""
    overrides = node_overrides(run.scenario, run.args.sim_time, params_file, run.plant)[name]
    parameters = [item for p in overrides for item in ('-p', f'{p.name}:={_yaml(p.value)}')]
    return [sys.executable, '-m', *CHILD_COMMANDS[name], '--ros-args',
            '--params-file', str(params_file), '-r', f'__ns:={run.args.namespace}',
            *parameters]


def _yaml(value) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def stop_children(children: Sequence[subprocess.Popen]) -> None:
    """
    SIGINT every child, wait up to :data:`CHILD_GRACE` s, then kill what is left.

    The children run in their own session, so a Ctrl-C in the terminal reaches
    only the launcher, and each child gets exactly one SIGINT from here.
    """
    for child in children:
        if child.poll() is None:
            child.send_signal(signal.SIGINT)
    deadline = time.monotonic() + CHILD_GRACE
    for child in children:
        try:
            child.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def run_processes(run: Run, context: Context) -> float:
    """Run the four nodes as child processes, the mission here; return the wall time (s)."""
    mission = Mission(run.scenario, run.period, run.capacity, run.args.sim_time,
                      from_topics=True, namespace=run.args.namespace, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(mission)
    children: List[subprocess.Popen] = []
    wall_time = 0.0
    try:
        for name in CHILD_COMMANDS:
            children.append(subprocess.Popen(child_command(name, run, run.params_file),
                                             start_new_session=True))
        wall_time = spin(run, executor, mission)
    finally:
        stop_children(children)
        run.finish(mission, wall_time)
        executor.shutdown()
        mission.destroy_node()
    return wall_time
