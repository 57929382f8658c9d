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
Build a vehicle plant from the ``plant_simulator`` parameters of ``config/auv_mpc.yaml``.

``plant`` selects the class from :data:`PLANTS` and ``vehicle`` the vehicle file
(:mod:`auv_mpc_ros.core.vehicle_file`: the 6-DOF parameters and the actuator
limits); the other keys (``integration_step``, ``seed``, ``current.*``, ``noise.*``,
``hydrodynamic_scale``, ``net_buoyancy``) configure it.  The linear plant also needs the speed
model of the speed controller (``model.*`` of node ``speed_controller``), so that
the paper's plant and the controller's model are the same numbers.
"""

import math
from typing import Any, Dict, Mapping, Optional

import numpy as np

from .actuators import ActuatorLimits
from .linear_plant import LinearPlant
from .models import speed_model
from .plant_base import NoiseStd, SensorNoise
from .remus100 import OceanCurrent, Remus100Plant
from .vehicle import Plant, VehicleState
from .vehicle_file import load_vehicle, Vehicle, with_net_buoyancy

Params = Mapping[str, Any]


def _noise(params: Params) -> SensorNoise:
    std = NoiseStd(**{group: float(params.get(f'noise.{group}_std', 0.0))
                      for group in ('position', 'angle', 'linear_velocity', 'angular_velocity')})
    return SensorNoise(std, seed=params.get('seed', 0))


def plant_vehicle(params: Params) -> Vehicle:
    """Return the vehicle of ``params['vehicle']`` (default remus100) with ``net_buoyancy``."""
    return with_net_buoyancy(load_vehicle(params.get('vehicle', 'remus100')),
                             float(params.get('net_buoyancy', 0.0)))


def actuator_limits(params: Params) -> ActuatorLimits:
    """Return the actuator limits of the vehicle of ``params`` (both plants saturate at them)."""
    return plant_vehicle(params).limits


def follow_vehicle_limits(params_by_node: Dict[str, Dict[str, Any]]) -> ActuatorLimits:
    """
    Set the controllers' input limits to the vehicle's actuators, in place; return those.

    The vehicle is ``plant_simulator.vehicle``; a controller whose
    ``limits.follow_vehicle`` is false keeps its ``limits.input_min/max``.
    """
    limits = actuator_limits(params_by_node['plant_simulator'])
    for axis, bounds in limits.command_ranges().items():
        params = params_by_node.get(f'{axis}_controller')  # autopilot.node_name (circular)
        if params is not None and params.get('limits.follow_vehicle', True):
            params['limits.input_min'], params['limits.input_max'] = bounds
    return limits


def _linear(params: Params, speed_params: Params) -> LinearPlant:
    model = speed_model(**{name: float(speed_params[f'model.{name}'])
                           for name in ('mass', 'damping', 'thrust_deduction')
                           if f'model.{name}' in speed_params})
    # The paper's actuators are instantaneous: saturation only, no lag or slew.
    return LinearPlant(dt=float(params.get('integration_step', 0.01)), speed=model,
                       limits=actuator_limits(params), noise=_noise(params))


def plant_name(params: Params) -> str:
    """Return the ``plant`` parameter (default ``remus100``)."""
    return params.get('plant', 'remus100')


def ocean_current(params: Params) -> OceanCurrent:
    """Return the constant current of the ``current.*`` parameters (m/s, rad)."""
    return OceanCurrent(speed=float(params.get('current.speed', 0.0)),
                        direction=float(params.get('current.direction', 0.0)),
                        vertical=float(params.get('current.vertical', 0.0)))


def params_current(params: Params) -> np.ndarray:
    """Return the NED current (m/s) of the plant ``params`` build; zero if it has none."""
    if plant_name(params) != 'remus100':  # the linear plant has no current
        return np.zeros(3)
    return ocean_current(params).ned()


def _remus100(params: Params, speed_params: Params) -> Remus100Plant:
    vehicle = plant_vehicle(params)
    return Remus100Plant(dt=float(params.get('integration_step', 0.01)),
                         parameters=vehicle.parameters, limits=vehicle.limits,
                         current=ocean_current(params),
                         noise=_noise(params),
                         hydrodynamic_scale=float(params.get('hydrodynamic_scale', 1.0)))


#: Plant builders by the ``plant`` parameter value.
PLANTS = {'linear': _linear, 'remus100': _remus100}


def make_plant(params: Params, speed_params: Optional[Params] = None) -> Plant:
    """
    Build the plant named by ``params['plant']``.

    :param params: flat ``plant_simulator`` parameters (``load_params()['plant_simulator']``);
        missing keys take the defaults of the classes.
    :param speed_params: flat ``speed_controller`` parameters, whose ``model.mass``,
        ``model.damping`` and ``model.thrust_deduction`` set the linear plant's
        speed model (defaults: :func:`~auv_mpc_ros.core.models.speed_model`'s).
        Ignored by ``remus100``.
    :return: a :class:`LinearPlant` or :class:`Remus100Plant`, not yet reset.
    """
    name = plant_name(params)
    if name not in PLANTS:
        raise ValueError(f'unknown plant {name!r}; valid choices: {sorted(PLANTS)}')
    return PLANTS[name](params, speed_params if speed_params is not None else {})


def initial_state(params: Params, plant: Plant) -> VehicleState:
    """
    Return the trimmed start state of the ``initial.*`` parameters for ``plant``.

    Depth ``initial.depth`` (m), heading ``initial.heading`` (rad), surge speed
    ``initial.speed`` (m/s) through the water, level, fins at zero and the thrust
    at the plant's ``trim_thrust`` for that speed (N; 0 for a plant without one).
    In a current the body velocities (over ground) carry the current too, so the
    vehicle starts in equilibrium instead of being hit by a current step.
    """
    speed = float(params.get('initial.speed', 0.0))
    values: Dict[str, float] = {
        'down': float(params.get('initial.depth', 0.0)),
        'yaw': float(params.get('initial.heading', 0.0)),
        'u': speed,
    }
    if not all(math.isfinite(value) for value in values.values()):
        raise ValueError(f'initial.* parameters must be finite, got {values}')
    current = getattr(plant, 'current', None)
    if current is not None:
        north, east, down = current.ned()
        yaw = values['yaw']
        values['u'] += math.cos(yaw) * north + math.sin(yaw) * east
        values['v'] = -math.sin(yaw) * north + math.cos(yaw) * east
        values['w'] = down
    trim = getattr(plant, 'trim_thrust', None)
    return VehicleState(thrust=trim(speed) if trim is not None else 0.0, **values)
