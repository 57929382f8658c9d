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


"""Headless runs of the control-quality tests, flown once per session and shared."""

from functools import lru_cache
from typing import Any, Mapping, Optional

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.simulation import run_scenario


def flown(scenario: str, plant_params: Optional[Mapping[str, Any]] = None,
          duration: Optional[float] = None):
    """Return (trajectory, metrics) of ``scenario`` with ``plant_simulator`` overrides."""
    return _flown(scenario, tuple(sorted((plant_params or {}).items())), duration)


@lru_cache(maxsize=None)
def _flown(scenario, plant_items, duration):
    params = load_params()
    params['plant_simulator'].update(dict(plant_items))
    trajectory = run_scenario(scenario, params=params, duration=duration)
    return trajectory, trajectory_metrics(trajectory, params_limits(params))
