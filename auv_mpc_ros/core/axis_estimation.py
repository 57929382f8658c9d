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
The state filter and current observer of an axis, built from its params (``estimator.*``).

The filter (:class:`~auv_mpc_ros.core.estimator.DisturbanceKalmanFilter`) runs
on the discretised model the axis' controller was designed on; the current
observer (:class:`~auv_mpc_ros.core.current.CurrentObserver`) estimates the
water current from the Doppler log and feeds the axes whose velocity is
measured over ground.
"""

from typing import Mapping, Optional

import numpy as np

from .config import require_params
from .controller import Controller
from .current import CurrentObserver
from .estimator import DisturbanceKalmanFilter
from .models import zoh


#: Per axis: the velocity state measured over ground, and the states its current moves.
CURRENT_STATES = {'steering': ('v', ()), 'depth': ('w', ('z',))}


def estimator_from_params(axis: str, node: str, params: Mapping,
                          controller: Controller) -> Optional[DisturbanceKalmanFilter]:
    """
    Build the state filter of ``estimator.*`` (None unless ``estimator.enabled``).

    :param node: the params-file section of ``params`` (named in a ValueError).
    """
    if not params.get('estimator.enabled', False):
        return None
    model = controller.model
    names = [f'estimator.measurement_std.{state}' for state in model.state_names]
    require_params(params, names + ['estimator.process_std', 'estimator.disturbance_std'])
    wrapped = controller.output_index if controller.wrap_output else None
    current_std = params.get('estimator.current_std', 0.0)
    current = {}
    if axis in CURRENT_STATES and current_std > 0.0:
        velocity, integrators = CURRENT_STATES[axis]
        current = {'current_state': model.state_index(velocity), 'current_std': current_std,
                   'current_integrators': tuple(model.state_index(s) for s in integrators)}
    if axis == 'speed' and params.get('model.actuator_time_constant', 0.0) > 0.0:
        # d is a force (the drag error of the speed model's tangent away from its
        # speed) acting where the thrust acts, not a bias of the measured thrust.
        effect = np.array(model.A[:, -1])
        effect[-1] = 0.0
        current['disturbance_input'] = zoh(model.A, effect,
                                           controller.settings.sample_time)[1][:, 0]
    try:
        return DisturbanceKalmanFilter(
            model.discretise(controller.settings.sample_time),
            [params[name] for name in names], params['estimator.process_std'],
            params['estimator.disturbance_std'], wrapped_state=wrapped, **current)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{node} estimator.* parameters: {error}') from None


#: The velocity sensor (the DVL) of each axis, whose noise the current observer assumes.
_VELOCITY_STATES = {'speed': 'u', 'steering': 'v', 'depth': 'w'}


def current_observer_from_params(axis: str, node: str,
                                 params: Mapping) -> Optional[CurrentObserver]:
    """
    Build the current observer (None unless ``estimator.enabled`` with ``estimator.current_std``).

    Its sway measurement is assumed as noisy as the axis' own velocity sensor
    (``estimator.measurement_std.u``, ``.v`` or ``.w``: the same Doppler log).

    :param node: the params-file section of ``params`` (named in a ValueError).
    """
    current_std = params.get('estimator.current_std', 0.0)
    if not (params.get('estimator.enabled', False) and current_std > 0.0):
        return None
    name = f'estimator.measurement_std.{_VELOCITY_STATES[axis]}'
    require_params(params, [name])
    try:
        return CurrentObserver(current_std, params[name])
    except (ValueError, TypeError) as error:
        raise ValueError(f'{node} estimator.* parameters: {error}') from None
