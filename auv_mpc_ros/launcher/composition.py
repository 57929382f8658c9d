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
The four nodes and a mission on one executor, as ros2/examples' composed.py does.

:func:`compose` builds them, :func:`close` tears them down;
:func:`run_in_process` is the launcher's default mode, and :func:`fly` (the
ROS counterpart of :func:`~auv_mpc_ros.core.simulation.simulate`) runs a
scenario in lockstep for the tests and benches.
"""

import functools
import os
import time
from typing import Dict, List, Mapping, Optional

from auv_mpc_ros.core.autopilot import AXES, match_plant, node_name
from auv_mpc_ros.core.config import DEFAULT_NAMESPACE, load_params
from auv_mpc_ros.core.scenarios import Scenario, SETPOINT_NAMES
from auv_mpc_ros.core.simulation import plant_current, Trajectory
from auv_mpc_ros.launcher.mission import Mission
from auv_mpc_ros.launcher.run import drain, Run, spin
from auv_mpc_ros.launcher.survey import add_guidance
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.node_process import spin_until
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

#: The four nodes of a vehicle, by name.
NODE_NAMES = (PLANT_NODE, *(node_name(axis) for axis in AXES))
#: Executors of the in-process mode by ``--executor`` name.
EXECUTORS = {'single': SingleThreadedExecutor, 'events': EventsExecutor}


def node_overrides(scenario: Scenario, sim_time: bool, params_file: os.PathLike,
                   plant: Optional[str] = None,
                   namespace: str = DEFAULT_NAMESPACE) -> Dict[str, List[Parameter]]:
    """
    Parameter overrides per node name: lockstep, the plant, its start, matched models.

    Lockstep controllers are driven by the stamps of the states they receive, so
    they need no /clock subscription (``use_sim_time`` stays false).  The
    steering and depth MPC models are those the headless simulator flies the
    plant with (:func:`~auv_mpc_ros.core.autopilot.match_plant`; only the values
    that differ from what ``params_file`` gives the nodes in ``namespace``).
    ``plant`` defaults to the file's ``plant_simulator.plant``.
    """
    params = load_params(params_file, namespace)
    matched = match_plant(params, plant or params[PLANT_NODE]['plant'])
    overrides = {node: [Parameter('lockstep', value=sim_time)] + [
        Parameter(name, value=value) for name, value in matched[node].items()
        if params[node].get(name) != value] for node in NODE_NAMES}
    overrides[PLANT_NODE] += [
        Parameter(f'initial.{name}', value=float(getattr(scenario.initial, name)))
        for name in SETPOINT_NAMES]
    if plant is not None:
        overrides[PLANT_NODE].append(Parameter('plant', value=plant))
    return overrides


def build_nodes(context: Context, params_file: os.PathLike, scenario: Scenario,
                sim_time: bool = True, plant: Optional[str] = None,
                namespace: str = qos.NAMESPACE) -> Dict[str, Node]:
    """
    Create the plant and the three controllers with the params file loaded.

    :param context: rclpy context the nodes belong to.
    :param params_file: ROS 2 params file (``/**/<node>`` sections), given to
        every node as ``--params-file``, plus the overrides of :func:`node_overrides`.
    :param scenario: gives the plant's initial speed, heading and depth.
    :param sim_time: lockstep sim time (the plant publishes /clock) or real time.
    :param plant: ``linear`` or ``remus100`` instead of the params file's choice.
    :param namespace: namespace of all four nodes.
    :return: nodes by name (``plant_simulator`` and ``<axis>_controller``).
    """
    overrides = node_overrides(scenario, sim_time, params_file, plant, namespace)
    speed_params = load_params(params_file, namespace)[node_name('speed')]
    cli_args = ['--ros-args', '--params-file', str(params_file)]
    nodes: Dict[str, Node] = {PLANT_NODE: PlantSimulator(
        namespace=namespace, speed_params=speed_params, context=context, cli_args=cli_args,
        parameter_overrides=overrides[PLANT_NODE])}
    for axis in AXES:
        nodes[node_name(axis)] = ControllerNode(
            axis, namespace=namespace, context=context, cli_args=cli_args,
            parameter_overrides=overrides[node_name(axis)])
    return nodes


def compose(context: Context, params_file: os.PathLike, scenario: Scenario,
            sim_time: bool = True, plant: Optional[str] = None,
            namespace: str = qos.NAMESPACE, capacity: int = 1024,
            executor_kind: str = 'single'):
    """
    Put the four nodes and a :class:`Mission` on one executor (not spun yet).

    ``executor_kind`` names one of :data:`EXECUTORS`.
    In lockstep the mission publishes the set points of each instant from the
    plant's instant hook.  Returns (nodes by name incl. ``mission``, executor).
    """
    nodes = build_nodes(context, params_file, scenario, sim_time, plant, namespace)
    period = load_params(params_file, namespace)[node_name(AXES[0])]['control_period']
    mission = Mission(scenario, period, capacity, sim_time, from_topics=not sim_time,
                      namespace=namespace, context=context)
    if sim_time:
        nodes[PLANT_NODE].add_instant_hook(functools.partial(
            mission.on_instant, nodes[PLANT_NODE], [nodes[node_name(axis)] for axis in AXES]))
    nodes['mission'] = mission
    executor = EXECUTORS[executor_kind](context=context)
    for node in nodes.values():
        executor.add_node(node)
    return nodes, executor


def close(executor: Executor, nodes: Mapping[str, Node]) -> None:
    """Shut the executor down and destroy the nodes (the composed.py teardown)."""
    executor.shutdown()
    for node in nodes.values():
        node.destroy_node()


def fly(context: Context, params_file: os.PathLike, scenario: Scenario, steps: int,
        plant: Optional[str] = None, namespace: str = qos.NAMESPACE,
        timeout: float = 120.0, executor_kind: str = 'single') -> Trajectory:
    """
    Fly ``steps`` control instants of ``scenario`` in lockstep in this process.

    The ROS counterpart of :func:`~auv_mpc_ros.core.simulation.simulate`;
    stops early (fewer rows) if ``timeout`` wall seconds pass first or the
    plant fails.
    """
    nodes, executor = compose(context, params_file, scenario, True, plant, namespace,
                              steps + 1, executor_kind)
    mission: Mission = nodes['mission']
    plant_node: PlantSimulator = nodes[PLANT_NODE]
    try:
        start = time.monotonic()
        spin_until(executor, lambda: mission.complete >= steps or plant_node.stopped, timeout)
        return mission.trajectory(plant_node.params['plant'], plant_node.plant.dt,
                                  time.monotonic() - start, steps,
                                  plant_current(plant_node.plant))
    finally:
        close(executor, nodes)


def run_in_process(run: Run, context: Context) -> float:
    """Run the four nodes and the mission on one executor here; return the wall time (s)."""
    # The recorder first: it is matched to the mission's latched set points while the
    # nodes are built (an in-process lockstep run may be over in 30 ms).
    recorder = run.recorder(context)
    nodes, executor = compose(context, run.params_file, run.scenario, run.args.sim_time,
                              run.plant, run.args.namespace, run.capacity, run.args.executor)
    if recorder is not None:
        nodes['bag_recorder'] = recorder
        executor.add_node(recorder)
    wall_time = 0.0
    try:
        if run.survey is not None:
            add_guidance(executor, nodes, context, run.params_file, run.survey,
                         run.args.sim_time, run.args.namespace)
        wall_time = spin(run, executor, nodes['mission'], nodes[PLANT_NODE])
        drain(executor, run, nodes['mission'], recorder)
    finally:
        run.finish(nodes['mission'])
        close(executor, nodes)
    return wall_time
