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
A vehicle described in a YAML file: every 6-DOF parameter and the actuators, with units.

A vehicle file (``config/vehicles/<name>.yaml``) has three maps::

    name: remus100
    parameters:                  # every field of Remus100Parameters
      mass: {value: 30.48, unit: kg, source: Prestero 2001}
      ...
    actuators:                   # every field of ActuatorLimits
      fin_max: {value: 0.237, unit: rad, source: Prestero 2001}
      ...

Each entry gives ``value`` and ``unit`` (which must be the field's SI unit, so a
file in degrees or rpm is refused instead of misread) and a ``source``.  With
``propulsion: rpm`` the thrust limit is the propeller's at ``rpm_max`` and the
top speed (:meth:`Remus100Parameters.max_thrust`) and the propeller lag is
``rpm_time_constant``: the file leaves ``thrust_max`` and ``thrust_time_constant``
out.  :func:`load_vehicle` takes a path or the name of an installed file.
"""

from dataclasses import dataclass, fields, replace
import os
from pathlib import Path
from typing import Any, Dict, Mapping, Union

import yaml

from .actuators import ActuatorLimits
from .config import default_params_file, read_yaml
from .remus100 import Remus100Parameters

#: Unit of each ActuatorLimits field (SI).
ACTUATOR_UNITS = {'fin_max': 'rad', 'fin_rate_max': 'rad/s', 'fin_time_constant': 's',
                  'thrust_min': 'N', 'thrust_max': 'N', 'thrust_time_constant': 's'}
#: Actuator entries that a vehicle with rpm propulsion derives from its propeller.
RPM_DERIVED = ('thrust_max', 'thrust_time_constant')


class VehicleFileError(ValueError):
    """A vehicle file that cannot be used; the message names the file and the field."""


@dataclass(frozen=True)
class Vehicle:
    """A vehicle: its name, 6-DOF parameters and actuator limits (SI)."""

    name: str
    parameters: Remus100Parameters
    limits: ActuatorLimits


def vehicles_dir() -> Path:
    """Return the folder of the shipped vehicle files (source tree, else the install)."""
    return default_params_file().parent / 'vehicles'


def vehicle_path(vehicle: Union[str, os.PathLike]) -> Path:
    """
    Resolve ``vehicle``: a path to a YAML file, or the name of a shipped vehicle file.

    A name (no ``/`` and no ``.yaml``) is looked up in :func:`vehicles_dir`.
    """
    text = os.fspath(vehicle)
    if os.sep in text or text.endswith(('.yaml', '.yml')):
        return Path(text).expanduser()
    return vehicles_dir() / f'{text}.yaml'


def _entry(path: Path, section: str, name: str, entry: Any, unit: str, kind: type) -> Any:
    where = f'{path}: {section}.{name}'
    if not isinstance(entry, dict) or 'value' not in entry:
        raise VehicleFileError(f'{where}: expected a map with value, unit and source')
    if entry.get('unit') != unit:
        raise VehicleFileError(f'{where}: unit must be {unit!r}, got {entry.get("unit")!r}')
    value = entry['value']
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind):
        raise VehicleFileError(f'{where}: expected a {kind.__name__}, got {value!r}')
    return value


def _section(path: Path, document: Mapping, section: str, expected: Mapping[str, Any],
             optional=()) -> Dict[str, Any]:
    entries = document.get(section)
    if not isinstance(entries, dict):
        raise VehicleFileError(f'{path}: no {section!r} map')
    unknown = sorted(set(entries) - set(expected))
    if unknown:
        raise VehicleFileError(f'{path}: {section}.{unknown[0]}: unknown field; valid: '
                               f'{", ".join(expected)}')
    missing = [name for name in expected if name not in entries and name not in optional]
    if missing:
        raise VehicleFileError(f'{path}: {section}.{missing[0]}: missing')
    return {name: _entry(path, section, name, entries[name], *expected[name])
            for name in expected if name in entries}


def parse_vehicle(document: Any, path: Path) -> Vehicle:
    """Build a :class:`Vehicle` from a parsed vehicle file; VehicleFileError naming the field."""
    if not isinstance(document, dict):
        raise VehicleFileError(f'{path}: expected a map with name, parameters and actuators')
    unknown = sorted(set(document) - {'name', 'description', 'parameters', 'actuators'})
    if unknown:
        raise VehicleFileError(f'{path}: {unknown[0]}: unknown top-level key')
    name = document.get('name')
    if not isinstance(name, str) or not name:
        raise VehicleFileError(f'{path}: name: expected a non-empty string')
    parameter_fields = {f.name: (f.metadata['unit'], f.type) for f in fields(Remus100Parameters)}
    values = _section(path, document, 'parameters', parameter_fields)
    try:
        parameters = Remus100Parameters(**values)
    except ValueError as error:
        raise VehicleFileError(f'{path}: parameters: {error}') from None
    rpm = parameters.propulsion == 'rpm'
    actuator_fields = {key: (unit, float) for key, unit in ACTUATOR_UNITS.items()}
    actuators = _section(path, document, 'actuators', actuator_fields,
                         optional=RPM_DERIVED if rpm else ())
    if rpm:
        given = [key for key in RPM_DERIVED if key in actuators]
        if given:
            raise VehicleFileError(
                f'{path}: actuators.{given[0]}: set by the propeller with propulsion rpm '
                '(rpm_max, rpm_time_constant); leave it out')
        actuators.update(thrust_max=parameters.max_thrust(), thrust_time_constant=0.0)
    try:
        limits = ActuatorLimits(**actuators)
    except ValueError as error:
        raise VehicleFileError(f'{path}: {error}') from None
    return Vehicle(name, parameters, limits)


def load_vehicle(vehicle: Union[str, os.PathLike] = 'remus100') -> Vehicle:
    """
    Read a vehicle file (a path or a shipped name) into a :class:`Vehicle`.

    Raises :class:`VehicleFileError` (a ValueError) naming the file and the
    offending field: missing, unknown, wrong unit, wrong type or out of range.
    """
    path = vehicle_path(vehicle)
    try:
        with open(path) as stream:
            document = read_yaml(stream)
    except OSError as error:
        raise VehicleFileError(f'vehicle {os.fspath(vehicle)!r}: cannot read {path}: '
                               f'{error.strerror}') from None
    except yaml.YAMLError as error:
        raise VehicleFileError(f'{path}: not valid YAML: {error}') from None
    return parse_vehicle(document, path)


def vehicle_document(vehicle: Vehicle, description: str = '') -> Dict[str, Any]:
    """Return the vehicle-file map of ``vehicle`` (what :func:`parse_vehicle` reads back)."""
    rpm = vehicle.parameters.propulsion == 'rpm'
    document: Dict[str, Any] = {'name': vehicle.name}
    if description:
        document['description'] = description
    document['parameters'] = {
        f.name: {'value': getattr(vehicle.parameters, f.name), 'unit': f.metadata['unit'],
                 'source': f.metadata['source']} for f in fields(Remus100Parameters)}
    document['actuators'] = {
        name: {'value': getattr(vehicle.limits, name), 'unit': unit, 'source': ''}
        for name, unit in ACTUATOR_UNITS.items() if not (rpm and name in RPM_DERIVED)}
    return document


def with_net_buoyancy(vehicle: Vehicle, net_buoyancy: float) -> Vehicle:
    """Return ``vehicle`` with ``net_buoyancy`` N added to its buoyancy (ballast change)."""
    if net_buoyancy == 0.0:
        return vehicle
    return replace(vehicle, parameters=replace(
        vehicle.parameters, buoyancy=vehicle.parameters.buoyancy + net_buoyancy))
