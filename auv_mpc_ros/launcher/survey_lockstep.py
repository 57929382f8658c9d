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
A mission file flown in lockstep in this process, for the tests and benches.

:func:`fly_survey` is to :func:`~auv_mpc_ros.core.survey.run_mission` what
:func:`~auv_mpc_ros.launcher.composition.fly` is to ``simulate``: the same
trajectory, bit for bit.
"""

import os
import time
from typing import Optional

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guide import guidance_settings
from auv_mpc_ros.core.simulation import control_steps, plant_current
from auv_mpc_ros.core.survey import MissionRun
from auv_mpc_ros.launcher.composition import close, compose
from auv_mpc_ros.launcher.survey import add_guidance, Survey
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.node_process import spin_until
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from rclpy.context import Context


def fly_survey(context: Context, params_file: os.PathLike, mission_file: os.PathLike,
               plant: Optional[str] = None, duration: Optional[float] = None,
               namespace: str = qos.NAMESPACE, timeout: float = 120.0,
               executor_kind: str = 'single') -> MissionRun:
    """
    Fly a mission file in lockstep in this process: the ROS counterpart of ``run_mission``.

    Stops early (fewer rows) if ``timeout`` wall seconds pass first or the plant fails.
    """
    params = load_params(params_file)
    survey = Survey.load(mission_file, params, plant, duration)
    steps = control_steps(survey.scenario.duration, guidance_settings(params).period)
    nodes, executor = compose(context, params_file, survey.scenario, True, plant, namespace,
                              steps + 1, executor_kind)
    log, plant_node = nodes['mission'], nodes[PLANT_NODE]
    try:
        add_guidance(executor, nodes, context, params_file, survey, True, namespace)
        start = time.monotonic()
        spin_until(executor, lambda: log.complete >= steps or plant_node.stopped, timeout)
        trajectory = log.trajectory(plant_node.params['plant'], plant_node.plant.dt,
                                    time.monotonic() - start, steps,
                                    plant_current(plant_node.plant))
        return survey.flown(trajectory, params)
    finally:
        close(executor, nodes)
