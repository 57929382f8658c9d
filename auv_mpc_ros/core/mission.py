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
Survey missions: waypoint files (YAML or CSV) and the lawnmower pattern.

Waypoints are local north / east (m) from the mission origin, which is the
vehicle's start (the ``odom`` origin), or latitude / longitude (degrees,
WGS-84) converted to local north / east around a given origin (flat-earth
approximation, good to centimetres over a few kilometres).  Depth in m
(positive down), speed in m/s: the speed flown on the leg that starts at
that waypoint.  Formats: docs/guidance.md.
"""

from dataclasses import dataclass, field
import math
import os
from pathlib import Path
from typing import Any, Mapping, Optional, Tuple

import yaml

from .config import check_keys, default_params_file, read_csv_rows, read_number
from .guidance import build_legs, Waypoint

#: WGS-84 semi-major axis (m) and first eccentricity squared.
WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3
#: Directory of the shipped missions, beside the params file.
MISSIONS_DIRECTORY = 'missions'
#: Shortest leg of a mission (m): closer consecutive waypoints are duplicates.
MIN_LEG_LENGTH = 1.0

_MISSION_KEYS = {'name', 'description', 'origin', 'speed', 'depth', 'waypoints', 'lawnmower'}
_LAWNMOWER_KEYS = {'origin', 'heading', 'line_length', 'line_spacing', 'lines', 'depth',
                   'speed'}
_LOCAL = ('north', 'east')
_GEODETIC = ('latitude', 'longitude')


@dataclass(frozen=True)
class Mission:
    """
    A path to survey: waypoints and which legs are survey lines.

    :param name: for logs and reports.
    :param waypoints: at least two; leg i runs from waypoint i to i + 1.
    :param lines: indices of the legs that are survey lines (the metrics'
        targets); default: every leg.
    :param description: free text.
    """

    name: str
    waypoints: Tuple[Waypoint, ...]
    lines: Tuple[int, ...] = field(default=())
    description: str = ''

    def __post_init__(self):
        waypoints = tuple(self.waypoints)
        build_legs(waypoints, 0.5, min_length=MIN_LEG_LENGTH)  # two points, no duplicates
        lines = tuple(self.lines) or tuple(range(len(waypoints) - 1))
        if any(not 0 <= line < len(waypoints) - 1 for line in lines):
            raise ValueError(f'mission {self.name!r}: line legs {lines} outside 0 .. '
                             f'{len(waypoints) - 2}')
        object.__setattr__(self, 'waypoints', waypoints)
        object.__setattr__(self, 'lines', lines)


def local_from_geodetic(latitude: float, longitude: float, origin_latitude: float,
                        origin_longitude: float) -> Tuple[float, float]:
    """
    Return (north, east) in m of a WGS-84 point relative to an origin (degrees in).

    Flat-earth approximation with the meridian and prime-vertical radii of
    curvature at the origin (Fossen 2021, section 2.5.2).
    """
    values = (latitude, longitude, origin_latitude, origin_longitude)
    if not all(math.isfinite(value) for value in values):
        raise ValueError(f'latitude / longitude must be finite, got {values}')
    if abs(latitude) > 90.0 or abs(origin_latitude) > 90.0:
        raise ValueError(f'latitude must lie in [-90, 90] deg, got {latitude}, '
                         f'{origin_latitude}')
    phi = math.radians(origin_latitude)
    denominator = 1.0 - WGS84_E2 * math.sin(phi) ** 2
    meridian = WGS84_A * (1.0 - WGS84_E2) / denominator ** 1.5
    prime_vertical = WGS84_A / math.sqrt(denominator)
    dlon = math.remainder(longitude - origin_longitude, 360.0)
    return (math.radians(latitude - origin_latitude) * meridian,
            math.radians(dlon) * prime_vertical * math.cos(phi))


def lawnmower(origin: Tuple[float, float], heading: float, line_length: float,
              line_spacing: float, lines: int, depth: float, speed: float,
              name: str = 'lawnmower') -> Mission:
    """
    Return the boustrophedon survey: ``lines`` parallel lines joined by transits.

    The first line starts at ``origin`` (north, east in m) and runs along
    ``heading`` (compass, rad) for ``line_length`` m; each next line lies
    ``line_spacing`` m to starboard of the previous one (negative: to port) and
    runs the other way.  Legs 0, 2, 4 ... are the lines, the odd legs the transits.

    :param depth: survey depth (m, positive down).
    :param speed: survey speed (m/s).
    """
    if isinstance(lines, bool) or not isinstance(lines, int) or lines < 1:
        raise ValueError(f'lines must be a positive whole number, got {lines!r}')
    values = {'heading': heading, 'line_length': line_length, 'line_spacing': line_spacing,
              'depth': depth, 'speed': speed, 'origin north': origin[0],
              'origin east': origin[1]}
    for what, value in values.items():
        if not math.isfinite(value):
            raise ValueError(f'lawnmower {what} must be finite, got {value}')
    if line_length < MIN_LEG_LENGTH or (lines > 1 and abs(line_spacing) < MIN_LEG_LENGTH):
        raise ValueError(f'lawnmower lines must be at least {MIN_LEG_LENGTH} m long and '
                         f'apart, got length {line_length} m, spacing {line_spacing} m')
    along = (math.cos(heading), math.sin(heading))
    across = (-along[1], along[0])  # to starboard of the first line
    points = []
    for line in range(lines):
        offset = line * line_spacing
        start = (origin[0] + offset * across[0], origin[1] + offset * across[1])
        end = (start[0] + line_length * along[0], start[1] + line_length * along[1])
        points += [start, end] if line % 2 == 0 else [end, start]
    waypoints = tuple(Waypoint(north, east, depth, speed) for north, east in points)
    return Mission(name, waypoints, lines=tuple(range(0, 2 * lines - 1, 2)),
                   description=f'lawnmower: {lines} lines x {line_length:g} m, '
                               f'{line_spacing:g} m apart, at {depth:g} m, {speed:g} m/s')


def _origin(data: Any, what: str) -> Optional[Tuple[float, float]]:
    if data is None:
        return None
    check_keys(data, set(_GEODETIC), what)
    if set(data) != set(_GEODETIC):
        raise ValueError(f'{what} needs latitude and longitude (degrees)')
    return tuple(read_number(data[key], f'{what} {key}') for key in _GEODETIC)


def waypoint_from_row(row: Mapping[str, Any], what: str,
                      origin: Optional[Tuple[float, float]] = None,
                      defaults: Optional[Mapping[str, float]] = None) -> Waypoint:
    """
    Build a waypoint from a map of north/east or latitude/longitude, depth, speed.

    :param row: the keys; depth and speed may be left to ``defaults``.
    :param what: names the row in error messages.
    :param origin: (latitude, longitude) in degrees for geodetic rows.
    :param defaults: depth and speed of rows without them.
    """
    check_keys(row, {*_LOCAL, *_GEODETIC, 'depth', 'speed'}, what)
    values = {**(defaults or {}), **{key: row[key] for key in row if row[key] is not None}}
    local, geodetic = set(_LOCAL) & set(values), set(_GEODETIC) & set(values)
    if geodetic and not local and set(_GEODETIC) <= geodetic:
        if origin is None:
            raise ValueError(f'{what}: latitude/longitude waypoints need an origin')
        north, east = local_from_geodetic(
            *(read_number(values[key], f'{what} {key}') for key in _GEODETIC), *origin)
    elif local == set(_LOCAL) and not geodetic:
        north, east = (read_number(values[key], f'{what} {key}') for key in _LOCAL)
    else:
        raise ValueError(f'{what}: give north and east (m) or latitude and longitude (deg)')
    missing = {'depth', 'speed'} - set(values)
    if missing:
        raise ValueError(f'{what}: missing {sorted(missing)} (or a mission-wide default)')
    return Waypoint(north, east, read_number(values['depth'], f'{what} depth'),
                    read_number(values['speed'], f'{what} speed'))


def mission_from_dict(data: Any, name: str) -> Mission:
    """
    Build a mission from its YAML map (``waypoints`` or ``lawnmower``; see docs/guidance.md).

    :param data: the map.
    :param name: mission name unless the map gives one.
    """
    check_keys(data, _MISSION_KEYS, f'mission {name!r}')
    name = str(data.get('name', name))
    description = str(data.get('description', ''))
    if ('waypoints' in data) == ('lawnmower' in data):
        raise ValueError(f'mission {name!r}: give either waypoints or lawnmower')
    if 'lawnmower' in data:
        pattern = data['lawnmower']
        check_keys(pattern, _LAWNMOWER_KEYS, f'mission {name!r} lawnmower')
        missing = _LAWNMOWER_KEYS - set(pattern)
        if missing:
            raise ValueError(f'mission {name!r} lawnmower: missing {sorted(missing)}')
        origin = pattern['origin']
        if not isinstance(origin, (list, tuple)) or len(origin) != 2:
            raise ValueError(f'mission {name!r} lawnmower origin must be [north, east] (m)')
        arguments = {key: read_number(pattern[key], f'lawnmower {key}')
                     for key in _LAWNMOWER_KEYS - {'origin', 'lines'}}
        mission = lawnmower(tuple(read_number(v, 'lawnmower origin') for v in origin),
                            lines=pattern['lines'], name=name, **arguments)
        return Mission(name, mission.waypoints, mission.lines,
                       description or mission.description)
    rows = data['waypoints']
    if not isinstance(rows, list):
        raise ValueError(f'mission {name!r}: waypoints must be a list of maps')
    origin = _origin(data.get('origin'), f'mission {name!r} origin')
    defaults = {key: read_number(data[key], f'mission {name!r} {key}')
                for key in ('depth', 'speed') if key in data}
    waypoints = [waypoint_from_row(row, f'mission {name!r} waypoint {index}', origin, defaults)
                 for index, row in enumerate(rows)]
    return Mission(name, tuple(waypoints), description=description)


def load_mission(path: os.PathLike) -> Mission:
    """
    Read a mission file: ``.yaml`` / ``.yml`` (a map) or ``.csv`` (one waypoint per row).

    A CSV has the header ``north,east,depth,speed`` or
    ``latitude,longitude,depth,speed``; latitude/longitude rows are taken
    relative to the first row (the mission origin).  ValueError naming the
    file and the problem.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f'mission file {path} does not exist')
    suffix = path.suffix.lower()
    if suffix == '.csv':
        rows = read_csv_rows(path, 'north,east,depth,speed')
        if not rows:
            raise ValueError(f'{path}: no waypoints')
        origin = tuple(rows[0][key] for key in _GEODETIC) \
            if set(_GEODETIC) <= set(rows[0]) else None
        data = {'waypoints': rows, 'origin': None if origin is None else
                dict(zip(_GEODETIC, origin))}
        if origin is None:
            data.pop('origin')
    elif suffix in ('.yaml', '.yml'):
        with open(path) as stream:
            try:
                data = yaml.safe_load(stream)
            except yaml.YAMLError as error:
                raise ValueError(f'{path}: not valid YAML: {error}') from None
    else:
        raise ValueError(f'{path}: mission files must end in .yaml, .yml or .csv')
    try:
        return mission_from_dict(data, path.stem)
    except ValueError as error:
        raise ValueError(f'{path}: {error}') from None


def find_mission_file(name: os.PathLike) -> Path:
    """
    Locate a mission file: ``name`` as a path, else in the shipped ``config/missions/``.

    ValueError listing the shipped missions when neither exists.
    """
    path = Path(name)
    if path.is_file():
        return path
    shipped = default_params_file().parent / MISSIONS_DIRECTORY
    if (shipped / path.name).is_file():
        return shipped / path.name
    known = sorted(p.name for p in shipped.glob('*')) if shipped.is_dir() else []
    raise ValueError(f'mission file {name} not found (shipped missions: '
                     f'{", ".join(known) or "none"})')
