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
from pathlib import Path
import signal
import subprocess
import sys
import tempfile
import time
from typing import List, Sequence

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import full_name, read_params_file, resolve
from auv_mpc_ros.launcher.composition import node_overrides
from auv_mpc_ros.launcher.mission import Mission
from auv_mpc_ros.launcher.run import drain, Run, spin
from auv_mpc_ros.launcher.survey import add_guidance
from auv_mpc_ros.nodes.node_process import LAUNCHER_PID_ENV
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
import yaml

#: Seconds a child process gets to exit after SIGINT before it is killed.
CHILD_GRACE = 10.0
#: Module (and argument) that runs each node as a child process.
CHILD_COMMANDS = {PLANT_NODE: ['auv_mpc_ros.nodes.plant_simulator'],
                  **{node_name(axis): ['auv_mpc_ros.nodes.controller_node', axis]
                     for axis in AXES}}


def child_params_file(run: Run, folder: Path) -> Path:
    """
    Write the one params file every child process loads; return its path.

    Per node, what the run's params file gives it (rcl's rule,
    :func:`auv_mpc_ros.core.config.resolve`, in the run's namespace) with the
    launcher's overrides (:func:`node_overrides`) on top, under ``/**/<node>``.
    As the child's only params file, nothing can outrank the overrides, whatever
    the order of the user's sections (a ``-p`` would lose to a ``/**/<node>``
    section that follows ``/**``).
    """
    sections = read_params_file(run.params_file)
    overrides = node_overrides(run.scenario, run.args.sim_time, run.params_file, run.plant,
                               run.args.namespace)
    document = {}
    # The plant starts the lockstep once the controllers, the mission (and a recorder, the
    # guidance) read.
    overrides[PLANT_NODE].append(Parameter('lockstep_subscribers', value=len(AXES) + 1 + (
        run.args.bag is not None) + (run.survey is not None)))
    for name in CHILD_COMMANDS:
        values = resolve(sections, full_name(name, run.args.namespace))
        values.update((p.name, p.value) for p in overrides[name])
        document[f'/**/{name}'] = {'ros__parameters': values}
    path = folder / 'params.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def child_command(name: str, run: Run, params_file: Path) -> List[str]:
    """Return the command line of the child process that runs node ``name``."""
    return [sys.executable, '-m', *CHILD_COMMANDS[name], '--ros-args',
            '--params-file', str(params_file), '-r', f'__ns:={run.args.namespace}']


def stop_children(children: Sequence[subprocess.Popen]) -> None:
    """
    SIGTERM every child, wait up to :data:`CHILD_GRACE` s, then kill what is left.

    The children run in their own session, so a Ctrl-C in the terminal reaches
    only the launcher, and each child gets exactly one SIGTERM from here: a node
    shuts down cleanly on it, and one still loading its modules ends at once
    (a SIGINT there would print a KeyboardInterrupt traceback).
    """
    for child in children:
        if child.poll() is None:
            child.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + CHILD_GRACE
    for child in children:
        try:
            child.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def run_processes(run: Run, context: Context) -> float:
    """Run the four nodes as child processes, the mission here; return the wall time (s)."""
    recorder = run.recorder(context)
    # Per set-point topic: each controller's two subscriptions, and the recorder's.
    mission = Mission(run.scenario, run.period, run.capacity, run.args.sim_time,
                      from_topics=True, namespace=run.args.namespace,
                      setpoint_readers=2 + (recorder is not None), context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(mission)
    nodes = {'mission': mission}
    if recorder is not None:
        executor.add_node(recorder)
    children: List[subprocess.Popen] = []
    wall_time = 0.0
    with tempfile.TemporaryDirectory(prefix='auv_mpc_launch_') as folder:
        try:
            if run.survey is not None:  # the guidance runs here, beside the mission
                add_guidance(executor, nodes, context, run.params_file, run.survey,
                             run.args.sim_time, run.args.namespace)
            params_file = child_params_file(run, Path(folder))
            environment = dict(os.environ, **{LAUNCHER_PID_ENV: str(os.getpid())})
            for name in CHILD_COMMANDS:
                children.append(subprocess.Popen(child_command(name, run, params_file),
                                                 start_new_session=True, env=environment))
            wall_time = spin(run, executor, mission)
            drain(executor, run, mission, recorder)
        finally:
            stop_children(children)  # before the params file goes
            run.finish(mission)
            executor.shutdown()
            for node in nodes.values():
                node.destroy_node()
            if recorder is not None:
                recorder.destroy_node()
    return wall_time
