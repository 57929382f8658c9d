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
One campaign run, as a Dask worker flies it: inputs in, one table row out.

:class:`CampaignContext` carries what every run shares (params, scenarios,
contender overlays); the client ships it to each worker once.  A worker builds
the autopilot of a (contender, plant) once and reuses it, reset, for every run
of that cell (:func:`simulate` resets it), and builds a fresh plant per run
from the perturbed ``plant_simulator`` parameters.  :func:`fly` never raises: a
run that raises or diverges becomes a row with its status and error.
"""

from dataclasses import dataclass, replace
import os
import time
from typing import Any, Dict, Optional, Tuple

from auv_mpc_ros.campaign.spec import (
    apply_overlay, CampaignSpec, INITIAL_PREFIX, PLANT_NODE, RunInputs)
from auv_mpc_ros.core.autopilot import Autopilot, AXES, match_plant
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.plant_base import PlantDivergedError
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.scenarios import load_scenario, Scenario
from auv_mpc_ros.core.simulation import simulate, Trajectory
import numpy as np

#: Run outcomes (the ``status`` column).
STATUS_OK, STATUS_DIVERGED, STATUS_ERROR = 'ok', 'diverged', 'error'

#: Trajectory traces kept per run (every TRACE_PERIOD s): column name -> state field.
TRACE_FIELDS = {'depth': 'down', 'pitch': 'pitch', 'heading': 'yaw', 'speed': 'u'}
TRACE_PERIOD = 1.0

#: Axis metrics kept as columns ``<axis>.<metric>`` (AxisMetrics fields).
METRICS = ('step_size', 'rise_time', 'settling_time', 'overshoot', 'overshoot_percent',
           'steady_state_error', 'iae', 'rms_error', 'max_abs_error', 'control_effort',
           'peak_input', 'input_violations', 'rate_violations', 'state_violations',
           'state_peak', 'reversals', 'hold_excursion')

#: Columns that depend on the machine, not on the run (left out of equality checks).
TIMING_COLUMNS = ('wall_time', 'cpu_time', 'worker')


@dataclass(frozen=True)
class CampaignContext:
    """What every run of a campaign shares, resolved on the client."""

    fingerprint: str
    params: Dict[str, Dict[str, Any]]
    scenarios: Dict[Tuple[str, str], Scenario]
    contenders: Dict[str, Dict[str, Dict[str, Any]]]
    duration: Optional[float]


def make_context(spec: CampaignSpec) -> CampaignContext:
    """Resolve the spec's params and scenarios (per plant) for the workers."""
    scenarios_file = (os.path.join(os.path.dirname(spec.params_file), 'scenarios.yaml')
                      if spec.params_file else None)
    scenarios = {(name, plant): load_scenario(name, plant, scenarios_file)
                 for name in spec.scenarios for plant in spec.plants}
    return CampaignContext(spec.fingerprint, spec.params(), scenarios, spec.contenders,
                           spec.duration)


#: Autopilots built by this worker process, by (campaign, contender, plant).
_AUTOPILOTS: Dict[Tuple[str, str, str], Autopilot] = {}


def autopilot_for(context: CampaignContext, contender: str, plant: str) -> Autopilot:
    """Return this process' autopilot of a cell, built on first use."""
    key = (context.fingerprint, contender, plant)
    if key not in _AUTOPILOTS:
        params = apply_overlay(context.params, context.contenders[contender])
        _AUTOPILOTS[key] = Autopilot.from_params(match_plant(params, plant))
    return _AUTOPILOTS[key]


def _scenario(context: CampaignContext, inputs: RunInputs) -> Scenario:
    scenario = context.scenarios[(inputs.scenario, inputs.plant)]
    initial = {name[len(INITIAL_PREFIX):]: value for name, value in inputs.perturbations.items()
               if name.startswith(INITIAL_PREFIX)}
    if not initial:
        return scenario
    return replace(scenario, initial=replace(scenario.initial, **initial))


def _plant_params(context: CampaignContext, inputs: RunInputs) -> Dict[str, Any]:
    plant_params = dict(context.params[PLANT_NODE])
    plant_params['plant'] = inputs.plant
    for name, value in inputs.perturbations.items():
        if not name.startswith(INITIAL_PREFIX):
            # Integer parameters (the noise seed) stay integers.
            original = plant_params.get(name)
            plant_params[name] = int(value) if isinstance(original, int) \
                and not isinstance(original, bool) else value
    return plant_params


def _metric_columns(trajectory: Trajectory, limits) -> Dict[str, Any]:
    metrics = trajectory_metrics(trajectory, limits)
    row: Dict[str, Any] = {}
    for axis in AXES:
        values = metrics[axis].to_dict()
        for name in METRICS:
            value = values[name]
            row[f'{axis}.{name}'] = None if value is None else float(value)
    row['depth.max_depth'] = float(np.max(trajectory.output('depth')))
    return row


def _traces(trajectory: Trajectory) -> Dict[str, list]:
    every = max(1, int(round(TRACE_PERIOD / trajectory.control_period)))
    return {f'trace.{name}': trajectory.field(field)[::every].tolist()
            for name, field in TRACE_FIELDS.items()}


def empty_row(inputs: RunInputs) -> Dict[str, Any]:
    """Return the input columns of a run's row."""
    row: Dict[str, Any] = {'index': inputs.index, 'scenario': inputs.scenario,
                           'plant': inputs.plant, 'contender': inputs.contender,
                           'replicate': inputs.replicate}
    row.update({f'p.{name}': value for name, value in inputs.perturbations.items()})
    return row


def fly(context: CampaignContext, inputs: RunInputs) -> Dict[str, Any]:
    """Fly one run and return its row (inputs, metrics, traces, status, error, timing)."""
    start, cpu_start = time.perf_counter(), time.process_time()
    row = empty_row(inputs)
    try:
        autopilot = autopilot_for(context, inputs.contender, inputs.plant)
        params = context.params
        plant = make_plant(_plant_params(context, inputs), params.get('speed_controller'))
        trajectory = simulate(plant, autopilot, _scenario(context, inputs),
                              duration=context.duration, plant_name=inputs.plant)
        row.update(_metric_columns(trajectory, params_limits(params)))
        row.update(_traces(trajectory))
        row.update(status=STATUS_OK, error='')
    except PlantDivergedError as error:
        row.update(status=STATUS_DIVERGED, error=str(error))
    except Exception as error:  # noqa: B902 - one bad run must never lose the campaign
        row.update(status=STATUS_ERROR, error=f'{type(error).__name__}: {error}')
    row['wall_time'] = time.perf_counter() - start
    row['cpu_time'] = time.process_time() - cpu_start
    row['worker'] = f'{os.uname().nodename}:{os.getpid()}'
    return row


def fly_index(context: CampaignContext, spec: CampaignSpec, index: int) -> Dict[str, Any]:
    """Fly run ``index`` of ``spec`` (what a Dask task calls)."""
    return fly(context, spec.run(index))
