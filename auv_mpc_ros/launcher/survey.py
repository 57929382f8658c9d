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
``auv_mpc_launch --mission FILE``: the guidance node beside the four nodes, and its report.

The launcher's :class:`~auv_mpc_ros.launcher.mission.Mission` node publishes
the survey's start set points once, before the first instant, and logs the
run; the :class:`~auv_mpc_ros.nodes.guidance_node.GuidanceNode` (in the
launcher's process, in both modes) flies the mission file from there.
:func:`~auv_mpc_ros.launcher.survey_lockstep.fly_survey` is the ROS
counterpart of :func:`~auv_mpc_ros.core.survey.run_mission`.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import sys
from typing import Any, Dict, Mapping, Optional, Tuple

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guidance import build_legs
from auv_mpc_ros.core.guide import guidance_settings, make_guide
from auv_mpc_ros.core.mission import find_mission_file, load_mission, Mission as SurveyMission
from auv_mpc_ros.core.plants import params_current
from auv_mpc_ros.core.scenarios import Scenario
from auv_mpc_ros.core.simulation import Trajectory
from auv_mpc_ros.core.survey import estimated_duration, horizontal, legs_table, \
    mission_scenario, MissionRun, replay_mission, start_setpoints, write_survey_files
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.guidance_node import GuidanceNode
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from rclpy.context import Context
from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter


@dataclass(frozen=True)
class Survey:
    """
    A mission file as the launcher runs it.

    ``scenario`` starts the vehicle as the headless run does (its set points
    are the start set points the Mission node publishes); ``current`` is the
    plant's (north, east m/s).
    """

    file: Path
    mission: SurveyMission
    scenario: Scenario
    current: Tuple[float, float]

    @classmethod
    def load(cls, mission_file: os.PathLike, params: Mapping[str, Mapping[str, Any]],
             plant: Optional[str] = None, duration: Optional[float] = None) -> 'Survey':
        """
        Read a mission file (a path, or a name in ``config/missions/``) and settle its run.

        :param params: the params file's contents.
        :param plant: the plant flown (its current sets the estimated duration).
        :param duration: run length (s); default the mission's estimated duration.
        ValueError naming the file and the problem (a waypoint outside the
        controllers' set-point ranges too).
        """
        path = find_mission_file(mission_file)
        mission = load_mission(path)
        try:  # the waypoints within the controllers' ranges, before anything runs
            make_guide(params).set_path(mission.waypoints)
        except ValueError as error:
            raise ValueError(f'{path}: {error}') from None
        settings = guidance_settings(params)
        plant_params = dict(params[PLANT_NODE])
        if plant is not None:
            plant_params['plant'] = plant
        current = horizontal(params_current(plant_params))
        if duration is None:
            duration = estimated_duration(build_legs(mission.waypoints, settings.dive_angle),
                                          current, settings.period)
        start = start_setpoints(mission, settings)
        return cls(path, mission, mission_scenario(mission, start, duration), current)

    def flown(self, trajectory: Trajectory,
              params: Mapping[str, Mapping[str, Any]]) -> MissionRun:
        """Return the :class:`MissionRun` of a launcher run (the guidance log replayed)."""
        return replay_mission(self.mission, trajectory, params, self.current)

    def write(self, trajectory: Trajectory, params: Mapping[str, Mapping[str, Any]],
              out: os.PathLike) -> Dict[str, Any]:
        """Write guidance.csv, track.png and depth_profile.png; return the mission report."""
        report = write_survey_files(self.flown(trajectory, params), out, params)
        print(legs_table(report), file=sys.stderr)
        return report


def add_guidance(executor: Executor, nodes: Dict[str, Node], context: Context,
                 params_file: os.PathLike, survey: Survey, sim_time: bool,
                 namespace: str = qos.NAMESPACE) -> GuidanceNode:
    """Create the guidance node flying ``survey``, put it on ``executor`` and in ``nodes``."""
    params = load_params(params_file)
    guidance = GuidanceNode(
        namespace=namespace, context=context,
        controllers={node_name(axis): params[node_name(axis)] for axis in AXES},
        cli_args=['--ros-args', '--params-file', str(params_file)],
        parameter_overrides=[Parameter('lockstep', value=sim_time),
                             Parameter('mission_file', value=str(survey.file))])
    nodes['guidance'] = guidance
    executor.add_node(guidance)
    return guidance
