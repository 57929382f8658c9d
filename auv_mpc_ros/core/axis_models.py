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
The linear model each axis flies, from its ``model.*`` params, at a surge speed (m/s).

Speed: the surge model with the drag tangent at the speed.  Steering and depth:
the paper's matrices, the linearisation of a vehicle file, or an identified model
(``model.source``).  :mod:`auv_mpc_ros.core.autopilot` designs its MPCs on them.
"""

from functools import lru_cache
from typing import Callable, Dict, Mapping

from .models import depth_model, LinearModel, speed_model, steering_model
from .remus100 import linearise, Remus100Plant
from .vehicle_file import load_vehicle

#: Speed model: the vehicle's (set by :func:`~auv_mpc_ros.core.autopilot.match_plant`) or
#: as identified (kept as given).
SPEED_MODEL_SOURCES = ('vehicle', 'identified')


@lru_cache(maxsize=None)
def _remus100_models(speed: float, vehicle: str) -> Dict[str, LinearModel]:
    return linearise(Remus100Plant(parameters=load_vehicle(vehicle).parameters), speed)


def flown_speed_model(params: Mapping, speed: float) -> LinearModel:
    """
    Surge model at ``speed``: with ``model.drag_coefficient`` C > 0 (drag C u|u|), R = 2 C u.

    The drag tangent at the flown speed: a fixed tangent (``model.damping``, at
    1.54 m/s) makes the model 1.5x too damped at 1 m/s on a draggy hull, which
    costs overshoot on a speed step.
    """
    source = params.get('model.source', 'vehicle')
    if source not in SPEED_MODEL_SOURCES:
        raise ValueError(f'speed_controller: model.source must be one of {SPEED_MODEL_SOURCES}, '
                         f'got {source!r}')
    drag = params.get('model.drag_coefficient', 0.0)
    damping = 2.0 * drag * speed if drag > 0.0 else params['model.damping']
    # Position is unobservable from u (zero gain): the controller uses the [u] part.
    return speed_model(params['model.mass'], damping,
                       params['model.thrust_deduction']).select(['u'])


def _identified_model(params: Mapping, axis: str, speed: float) -> LinearModel:
    # Imported here: identification needs scipy.optimize and scipy.signal (~0.5 s of
    # start-up), which only a controller flying an identified model uses.
    from .identified_models import identified_model
    return identified_model(params.get('model.identified_file', ''), axis, speed)


def flown_fin_model(axis: str) -> Callable[[Mapping, float], LinearModel]:
    """
    Steering or depth model from ``model.source``: the paper's matrices or remus100's.

    The remus100 model is the linearisation of the vehicle file ``model.vehicle``
    (default remus100) at the given surge speed; the paper gives only the one at 1.54 m/s.
    """
    paper = {'steering': steering_model, 'depth': depth_model}[axis]
    sources = {'paper': lambda params, speed: paper(),
               'remus100': lambda params, speed: _remus100_models(
                   speed, params.get('model.vehicle', 'remus100'))[axis],
               'identified': lambda params, speed: _identified_model(params, axis, speed)}

    def build(params: Mapping, speed: float) -> LinearModel:
        source = params['model.source']
        if source not in sources:
            raise ValueError(f'model.source must be one of {sorted(sources)}, got {source!r}')
        return sources[source](params, speed)
    return build
