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
The three decoupled autopilots (speed, steering, depth) built from the params file.

Each axis (:class:`~auv_mpc_ros.core.axis_controller.AxisController`) maps fields
of the full :class:`VehicleState` onto the state of the paper's subsystem model,
owns its :class:`Controller` designs, and writes one actuator command.  This
module builds them from the params and matches them to the plant.  The same
objects drive the headless simulator and the ROS nodes.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Mapping, Optional, Tuple

# The axes' command and set-point fields are part of this module's interface (re-exported).
from .axis_controller import AxisController, COMMAND_FIELDS, SETPOINT_FIELDS  # noqa: F401
from .axis_estimation import current_observer_from_params, estimator_from_params
from .axis_models import flown_fin_model, flown_speed_model
from .classical import classical_law
from .config import require_params
from .continuous import continuous_from_params
from .control_law import InputLimits, StateLimit, StepResult
from .controller import Controller, MpcSettings
from .current import CurrentObserver
from .models import LinearModel, NOMINAL_SPEED, with_actuator_lag
from .plants import follow_vehicle_limits, plant_vehicle
from .vehicle import Commands, Setpoints, VehicleState

AXES = ('speed', 'steering', 'depth')


def node_name(axis: str) -> str:
    """ROS node (and params-file section) name of an axis controller."""
    return f'{axis}_controller'


#: The fin model each plant is flown with: its own linearisation at 1.54 m/s.
PLANT_MODEL_SOURCES = {'linear': 'paper', 'remus100': 'remus100'}


def match_plant(params_by_node: Mapping[str, Mapping], plant: str) -> Dict[str, Dict[str, Any]]:
    """
    Copy of the params with the steering and depth MPC models made those of ``plant``.

    The paper's matrices with instantaneous fins, no state filter and the paper's
    bare MPC (no set-point governor, ride-quality weights or delayed pitch limit)
    fly the ``linear`` plant (which is exactly that); ``remus100`` is flown with its
    numerical linearisation and the fin lag of ``plant_simulator``
    (the vehicle's ``fin_time_constant``; input limits: see
    :func:`~auv_mpc_ros.core.plants.follow_vehicle_limits`): the
    paper's depth model is linearly unstable in closed loop on remus100 (its
    stern plane is 0.22-0.44 as effective), and an unmodelled 0.1 s fin lag
    turns the depth loop into a limit cycle.  ValueError for an unknown plant.
    """
    if plant not in PLANT_MODEL_SOURCES:
        raise ValueError(f'unknown plant {plant!r}; choose one of {sorted(PLANT_MODEL_SOURCES)}')
    matched = {node: dict(params) for node, params in params_by_node.items()}
    limits = follow_vehicle_limits(matched)
    lag = 0.0 if plant == 'linear' else limits.fin_time_constant
    vehicle = matched['plant_simulator'].get('vehicle', 'remus100')
    for axis in ('steering', 'depth'):
        if matched[node_name(axis)].get('model.source') == 'identified':
            continue  # the user's identified model and lag of this very vehicle
        matched[node_name(axis)]['model.source'] = PLANT_MODEL_SOURCES[plant]
        matched[node_name(axis)]['model.actuator_time_constant'] = lag
        matched[node_name(axis)]['model.vehicle'] = vehicle
    if plant == 'linear':  # the paper's noise-free plant, flown by the paper's bare MPC
        for axis in AXES:
            bare = matched[node_name(axis)]
            bare['estimator.enabled'] = False
            if 'limits.attitude_first_sample' in bare:  # depth: the pitch limit from sample 1
                bare['limits.attitude_first_sample'] = 1
            bare['mpc.error_max'] = 0.0  # no set-point governor
            if HOLD_WEIGHT in bare:
                bare[HOLD_WEIGHT] = 0.0  # one design
            for name in [name for name in bare if name.startswith(INCREMENT_WEIGHT)]:
                bare[name] = 0.0  # no ride-quality cost
    elif matched[node_name('speed')].get('model.source', 'vehicle') != 'identified':
        matched[node_name('speed')].update(_speed_model_of(plant_vehicle(
            matched['plant_simulator']), limits.thrust_time_constant))
    return matched


def _speed_model_of(vehicle, thrust_time_constant: float) -> Dict[str, float]:
    """
    Speed-model parameters of a 6-DOF vehicle: its surge mass, drag, propeller lag.

    The drag coefficient gives the speed model its tangent at each scheduled
    speed (``model.damping`` is the one at the nominal speed), and the
    lag that of the thrust: the shaft-speed lag of an rpm-driven propeller
    (thrust ~ n^2 has the same small-signal time constant), else the thrust lag.
    """
    p = vehicle.parameters
    lag = p.rpm_time_constant if p.propulsion == 'rpm' else thrust_time_constant
    return {'model.mass': p.mass - p.X_udot,
            'model.drag_coefficient': -p.surge_drag_coefficient(),
            'model.damping': -2.0 * p.surge_drag_coefficient() * NOMINAL_SPEED,
            'model.thrust_deduction': p.thrust_deduction,
            'model.actuator_time_constant': lag}


def _depth_limits(params: Mapping) -> Tuple[StateLimit, ...]:
    first = params.get('limits.attitude_first_sample', 1)
    return (StateLimit('theta', -params['limits.pitch_max'], params['limits.pitch_max'],
                       first_sample=first),
            StateLimit('z', lower=params['limits.depth_min'],
                       penalty=params['limits.depth_min_penalty']))


@dataclass(frozen=True)
class AxisSpec:
    """How one axis builds its model and state limits from its params."""

    build_model: Callable[[Mapping, float], LinearModel]
    build_state_limits: Callable[[Mapping], Tuple[StateLimit, ...]]
    wrap_output: bool
    schedulable: Callable[[Mapping], bool]


def _fin_schedulable(params: Mapping) -> bool:
    return params.get('model.source') in ('remus100', 'identified')


AXIS_SPECS = {
    'speed': AxisSpec(flown_speed_model, lambda params: (), False,
                      lambda params: params.get('model.drag_coefficient', 0.0) > 0.0),
    'steering': AxisSpec(flown_fin_model('steering'), lambda params: (), True, _fin_schedulable),
    'depth': AxisSpec(flown_fin_model('depth'), _depth_limits, False, _fin_schedulable),
}


#: Params prefix of the weights on squared state increments (``mpc.increment_weight.theta``).
INCREMENT_WEIGHT = 'mpc.increment_weight.'


def controller_from_params(axis: str, params: Mapping,
                           speed: float = NOMINAL_SPEED) -> Controller:
    """
    Build the :class:`Controller` of ``axis`` from its flat params-file section.

    :param speed: surge speed (m/s) of the model's operating point, where the
        model source has more than one (remus100).
    Raises ValueError naming the offending parameter(s).
    """
    if axis not in AXIS_SPECS:
        raise ValueError(f'unknown axis {axis!r}; choose one of {AXES}')
    spec = AXIS_SPECS[axis]
    settings_names = {
        'sample_time': 'control_period', 'laguerre_pole': 'mpc.laguerre_pole',
        'laguerre_terms': 'mpc.laguerre_terms', 'prediction_horizon': 'mpc.prediction_horizon',
        'output_weight': 'mpc.output_weight', 'input_rate_weight': 'mpc.input_rate_weight'}
    limit_names = {'lower': 'limits.input_min', 'upper': 'limits.input_max',
                   'rate': 'limits.input_rate_max'}
    require_params(params, list(settings_names.values()) + list(limit_names.values()))
    optional = {'error_max': params.get('mpc.error_max', 0.0) or math.inf,  # 0.0: none
                'increment_weights': tuple(
                    (name[len(INCREMENT_WEIGHT):], weight) for name, weight in sorted(
                        params.items()) if name.startswith(INCREMENT_WEIGHT))}
    try:
        settings = MpcSettings(**{key: params[name] for key, name in settings_names.items()},
                               **optional)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{node_name(axis)} mpc/control_period parameters: {error}') from None
    try:
        limits = InputLimits(**{key: params[name] for key, name in limit_names.items()})
        state_limits = spec.build_state_limits(params)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{node_name(axis)} limits.* parameters: {error}') from None
    except KeyError as error:
        raise ValueError(f'missing parameter: {error.args[0]}') from None
    try:
        model = spec.build_model(params, speed)
        lag = params.get('model.actuator_time_constant', 0.0)
        if lag > 0.0:
            model = with_actuator_lag(model, lag)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{node_name(axis)} model.* parameters: {error}') from None
    except KeyError as error:
        raise ValueError(f'missing parameter: {error.args[0]}') from None
    kind = params.get('controller.kind', 'mpc')
    if kind not in CONTROLLER_KINDS:
        raise ValueError(f'{node_name(axis)}: controller.kind must be one of '
                         f'{sorted(CONTROLLER_KINDS)}, got {kind!r}')
    return CONTROLLER_KINDS[kind](axis, params, model, settings, limits, state_limits, speed)


def _mpc_law(axis: str, params: Mapping, model: LinearModel, settings: MpcSettings,
             limits: InputLimits, state_limits, speed: float):
    form = params.get('mpc.form', 'discrete')
    if form not in MPC_FORMS:
        raise ValueError(f'{node_name(axis)}: mpc.form must be one of {sorted(MPC_FORMS)}, '
                         f'got {form!r}')
    return MPC_FORMS[form](params, model, settings, limits, state_limits,
                           AXIS_SPECS[axis].wrap_output)


#: The MPC of each ``mpc.form``: the discrete Laguerre law, or the paper's continuous one.
MPC_FORMS = {'discrete': lambda params, *design: Controller(*design),
             'continuous': continuous_from_params}

#: The control law of each ``controller.kind``: the MPC (``mpc.form`` discrete or
#: continuous) or the classical autopilot of :mod:`auv_mpc_ros.core.classical`.
CONTROLLER_KINDS = {'mpc': _mpc_law, 'classical': classical_law}


def build_axis_controller(axis: str, params: Mapping) -> AxisController:
    """
    Build the :class:`AxisController` of ``axis`` from its flat params-file section.

    Steering and depth on the remus100 model, and speed with a drag coefficient, are
    scheduled on the surge speeds of ``model.schedule_speeds`` (m/s) when given; the
    paper's models have one speed.
    """
    controller = controller_from_params(axis, params)
    setpoint_range = (params.get('setpoint.min', -math.inf), params.get('setpoint.max', math.inf))
    if not setpoint_range[0] < setpoint_range[1]:
        raise ValueError(f'{node_name(axis)}: need setpoint.min < setpoint.max, got '
                         f'{setpoint_range}')
    speeds = params.get('model.schedule_speeds', ())
    if not AXIS_SPECS[axis].schedulable(params):
        speeds = ()
    if not all(isinstance(s, (int, float)) and 0.3 <= s <= 3.0 for s in speeds):
        raise ValueError(f'{node_name(axis)}: model.schedule_speeds must be surge speeds in '
                         f'[0.3, 3.0] m/s, got {speeds}')
    schedule = {float(s): controller_from_params(axis, params, float(s)) for s in speeds}
    return AxisController(axis, controller, setpoint_range, schedule,
                          estimator_from_params(axis, node_name(axis), params, controller),
                          current_observer_from_params(axis, node_name(axis), params),
                          *_hold_designs(axis, params, speeds))


def _hold_designs(axis: str, params: Mapping, speeds) -> Tuple[Optional[
        Tuple[float, Controller, Dict[float, Controller]]], ...]:
    """
    Return the hold design and the filtered one of ``mpc.hold.*`` (each None if none).

    The hold design, (band, controller, schedule), is the MPC's with
    ``mpc.hold.input_rate_weight`` as its input-rate weight R_L, flown within
    ``mpc.hold.band`` of the set point (and in a steady descent).  With
    ``mpc.hold.command_time_constant`` T > 0 the hold within the band flies the
    filtered one, (T, controller, schedule): the hold design with a command filter
    of time constant T as its actuator lag (in place of the servo's, which it
    needs to have: ``model.actuator_time_constant``).
    """
    weight = params.get(HOLD_WEIGHT, 0.0)
    if not weight or params.get('controller.kind', 'mpc') != 'mpc':
        return None, None
    require_params(params, [HOLD_BAND])
    band = params[HOLD_BAND]
    if not (isinstance(band, (int, float)) and band > 0.0 and weight > 0.0):
        raise ValueError(f'{node_name(axis)}: {HOLD_WEIGHT} and {HOLD_BAND} must be positive, '
                         f'got {weight}, {band}')
    held = dict(params, **{'mpc.input_rate_weight': weight})
    hold = (float(band), controller_from_params(axis, held),
            {float(s): controller_from_params(axis, held, float(s)) for s in speeds})
    time_constant = params.get(HOLD_FILTER, 0.0)
    if not time_constant:
        return hold, None
    if not (isinstance(time_constant, (int, float)) and time_constant > 0.0
            and params.get('model.actuator_time_constant', 0.0) > 0.0):
        raise ValueError(f'{node_name(axis)}: {HOLD_FILTER} must be >= 0 and needs a '
                         f'model.actuator_time_constant > 0, got {time_constant}')
    filtered = dict(held, **{'model.actuator_time_constant': time_constant})
    return hold, (float(time_constant), controller_from_params(axis, filtered),
                  {float(s): controller_from_params(axis, filtered, float(s)) for s in speeds})


#: Params of the hold design: its input-rate weight R_L (0.0: none) and its error band.
HOLD_WEIGHT, HOLD_BAND = 'mpc.hold.input_rate_weight', 'mpc.hold.band'
#: Param of the filtered hold design: its command filter's time constant (s; 0.0: none).
HOLD_FILTER = 'mpc.hold.command_time_constant'


class Autopilot:
    """
    The three axis controllers stepped together at one control period.

    Axes whose current observers are alike (the same gain and estimate: the shipped
    params give each axis' the same noise levels) share the first axis' observer,
    which takes each measured state once per step for the three of them (a ROS
    controller node runs its own on the same states, with the same result).
    """

    def __init__(self, controllers: Mapping[str, AxisController]):
        """Combine one :class:`AxisController` per axis of :data:`AXES`."""
        if set(controllers) != set(AXES):
            raise ValueError(f'need one controller per axis {AXES}, got {sorted(controllers)}')
        periods = {c.controller.settings.sample_time for c in controllers.values()}
        if len(periods) != 1:
            raise ValueError(f'all axes must share one control period, got {sorted(periods)}')
        self.controllers: Dict[str, AxisController] = dict(controllers)
        self.control_period = periods.pop()
        observers = [self.controllers[axis].current_observer for axis in AXES]
        shared = observers[0]
        if shared is not None and all(other is not None and vars(other) == vars(shared)
                                      for other in observers[1:]):
            for controller in self.controllers.values():
                controller.current_observer = shared
        else:
            shared = None
        #: The current observer of all three axes (None: each axis has its own, or none).
        self.current_observer: Optional[CurrentObserver] = shared

    @classmethod
    def from_params(cls, params_by_node: Mapping[str, Mapping]) -> 'Autopilot':
        """Build from :func:`auv_mpc_ros.core.config.load_params` output."""
        return cls({axis: build_axis_controller(axis, params_by_node[node_name(axis)])
                    for axis in AXES})

    def step(self, state: VehicleState,
             setpoints: Setpoints) -> Tuple[Commands, Dict[str, StepResult]]:
        """Commands for the coming control period and each axis' step result."""
        controllers = self.controllers
        observer = self.current_observer
        current = None if observer is None else observer.update(state)
        results = {'speed': controllers['speed'].step(state, setpoints.speed, current),
                   'steering': controllers['steering'].step(state, setpoints.heading, current),
                   'depth': controllers['depth'].step(state, setpoints.depth, current)}
        commands = Commands(thrust=results['speed'].input, rudder=results['steering'].input,
                            stern_plane=results['depth'].input)
        return commands, results

    def reset(self) -> None:
        """Reset every axis (bumpless restart from the actuator positions)."""
        for controller in self.controllers.values():
            controller.reset()
