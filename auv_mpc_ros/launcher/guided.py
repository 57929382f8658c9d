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
Missions in the launcher: the guidance node beside the four nodes, and its report.

The launcher's :class:`~auv_mpc_ros.launcher.mission.Mission` node publishes
the mission's start set points once (before the first instant) and logs the
run; the :class:`~auv_mpc_ros.nodes.guidance_node.GuidanceNode` flies the
mission file from there.  :func:`fly_mission` is the ROS counterpart of
:func:`~auv_mpc_ros.core.survey.run_mission`, bit for bit in lockstep.
"""

import os
import time
from typing import Any, Dict, Mapping, Optional, Tuple

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guidance import build_legs
from auv_mpc_ros.core.guide import guidance_settings
from auv_mpc_ros.core.mission import find_mission_file, load_mission, Mission as SurveyMission
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.scenarios import Scenario
from auv_mpc_ros.core.simulation import control_steps, Trajectory
from auv_mpc_ros.core.survey import estimated_duration, mission_scenario, MissionRun, \
    plant_current, start_setpoints
from auv_mpc_ros.launcher.composition import close, compose
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.guidance_node import GuidanceNode
from auv_mpc_ros.nodes.params import PLANT_NODE, spin_until
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter


def guided_scenario(mission_file: os.PathLike, params: Mapping[str, Mapping[str, Any]],
                    plant: Optional[str] = None,
                    duration: Optional[float] = None) -> Tuple[SurveyMission, Scenario,
                                                               Tuple[float, float]]:
    """
    Load a mission file and the scenario the launcher runs it under.

    :param mission_file: a path, or a name in the shipped ``config/missions/``.
    :param params: the params file's contents.
    :param plant: the plant flown (its current sets the estimated duration).
    :param duration: run length (s); default the mission's estimated duration.
    :return: (mission, scenario with the start set points, current north/east m/s).
    """
    mission = load_mission(find_mission_file(mission_file))
    settings = guidance_settings(params)
    plant_params = dict(params[PLANT_NODE])
    if plant is not None:
        plant_params['plant'] = plant
    current = plant_current(make_plant(plant_params, params.get(node_name('speed'))))
    if duration is None:
        duration = estimated_duration(build_legs(mission.waypoints, settings.dive_angle),
                                      current, settings.period)
    return mission, mission_scenario(mission, start_setpoints(mission, settings),
                                     duration), current


def add_guidance(executor: Executor, nodes: Dict[str, Node], context: Context,
                 params_file: os.PathLike, mission_file: os.PathLike, sim_time: bool,
                 namespace: str = qos.NAMESPACE) -> GuidanceNode:
    """
    Create the guidance node flying ``mission_file``, put it on ``executor`` and in ``nodes``.

    It records its outputs (for :func:`guided_run`); ValueError / ParameterError
    for a bad mission file.
    """
    params = load_params(params_file)
    guidance = GuidanceNode(
        namespace=namespace, record=True, context=context,
        controllers={node_name(axis): params[node_name(axis)] for axis in AXES},
        cli_args=['--ros-args', '--params-file', str(params_file)],
        parameter_overrides=[Parameter('lockstep', value=sim_time),
                             Parameter('mission_file', value=str(mission_file))])
    nodes['guidance'] = guidance
    executor.add_node(guidance)
    return guidance


def guided_run(mission: SurveyMission, trajectory: Trajectory, guidance: GuidanceNode,
               current: Tuple[float, float]) -> MissionRun:
    """Return the :class:`MissionRun` of a launcher run from its log and its guidance node."""
    return MissionRun.from_outputs(mission, trajectory, guidance.guide,
                                   guidance.outputs[:trajectory.n_steps], current)


def fly_mission(context: Context, params_file: os.PathLike, mission_file: os.PathLike,
                plant: Optional[str] = None, duration: Optional[float] = None,
                namespace: str = qos.NAMESPACE, timeout: float = 120.0,
                executor_kind: str = 'single') -> MissionRun:
    """
    Fly a mission file in lockstep in this process: the ROS counterpart of ``run_mission``.

    Stops early (fewer rows) if ``timeout`` wall seconds pass first or the plant fails.
    """
    params = load_params(params_file)
    mission, scenario, current = guided_scenario(mission_file, params, plant, duration)
    steps = control_steps(scenario.duration, guidance_settings(params).period)
    nodes, executor = compose(context, params_file, scenario, True, plant, namespace,
                              steps + 1, executor_kind)
    log, plant_node = nodes['mission'], nodes[PLANT_NODE]
    try:
        guidance = add_guidance(executor, nodes, context, params_file, mission_file, True,
                                namespace)
        start = time.monotonic()
        spin_until(executor, lambda: log.complete >= steps or plant_node.stopped, timeout)
        trajectory = log.trajectory(plant_node.params['plant'], plant_node.plant.dt,
                                    time.monotonic() - start, steps)
        return guided_run(mission, trajectory, guidance, current)
    finally:
        close(executor, nodes)
