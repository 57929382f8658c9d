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
The campaign spec: what to fly, against what, under which perturbations.

A spec (YAML) names scenarios, plants, contenders (params overlays, and grids
that expand into contenders), perturbations with their distributions, the
number of runs per cell and a master seed.  The cells are the product
scenario x plant x contender, in spec order; run ``index`` is replicate
``index % runs_per_cell`` of cell ``index // runs_per_cell``.

Each perturbation of replicate r is drawn from its own generator seeded by
(seed, r, name), so a run is reproducible from (spec, index) alone, every
contender of a (scenario, plant) meets the same perturbed vehicles (paired
comparisons), and adding a perturbation leaves the others' draws unchanged.

Spec keys (see config/campaigns/survey_robustness.yaml)::

    name: survey-robustness
    seed: 2026                      # master seed
    runs_per_cell: 200
    scenarios: [survey]             # config/scenarios.yaml names
    plants: [remus100]
    duration: 300.0                 # optional, s (default: each scenario's)
    params_file: null               # optional ROS params file (default: the shipped one)
    contenders:                     # name: overlay {node: {flat.parameter: value}}
      discrete-mpc: {}              #   node "controllers" = all three controller nodes
      classical: {controllers: {controller.kind: classical}}
    grids:                          # name: overlay + axes, one contender per combination
      depth-rate-weight:
        overlay: {}
        axes: {depth_controller.mpc.input_rate_weight: [5.0, 20.0, 80.0]}
    perturbations:                  # plant_simulator parameter: distribution
      hydrodynamic_scale: {uniform: [0.8, 1.2]}
      net_buoyancy: {normal: [0.0, 3.0]}   # mean, std
      seed: {integers: [0, 1000000]}       # low (inclusive), high (exclusive)
      current.direction: {choice: [0.0, 1.57]}
      noise.position_std: 0.02             # a constant
      initial.depth: {uniform: [0.0, 2.0]} # initial.speed/heading/depth: the run's start

``initial.*`` perturbations replace the scenario's initial speed, heading or
depth; every other name must be a ``plant_simulator`` parameter.
"""

from dataclasses import dataclass
import hashlib
import itertools
import json
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple
import zlib

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import load_params, read_number, read_yaml
from auv_mpc_ros.core.plants import PLANTS
from auv_mpc_ros.core.scenarios import load_scenario_table, SETPOINT_NAMES
import numpy as np
import yaml

#: Overlay node that stands for the three controller nodes.
ALL_CONTROLLERS = 'controllers'
PLANT_NODE = 'plant_simulator'
INITIAL_PREFIX = 'initial.'

_SPEC_KEYS = {'name', 'seed', 'runs_per_cell', 'scenarios', 'plants', 'duration',
              'params_file', 'contenders', 'grids', 'perturbations', 'description'}
_REQUIRED_KEYS = ('name', 'seed', 'runs_per_cell', 'scenarios', 'plants', 'contenders')


def _draw_uniform(rng: np.random.Generator, args: List[float]) -> float:
    return float(rng.uniform(args[0], args[1]))


def _draw_normal(rng: np.random.Generator, args: List[float]) -> float:
    return float(rng.normal(args[0], args[1]))


def _draw_integers(rng: np.random.Generator, args: List[float]) -> float:
    return float(rng.integers(int(args[0]), int(args[1])))


def _draw_choice(rng: np.random.Generator, args: List[float]) -> float:
    return float(args[int(rng.integers(len(args)))])


def _check_pair(args: List[float], name: str, kind: str) -> None:
    if len(args) != 2:
        raise ValueError(f'perturbation {name!r}: {kind} needs [a, b], got {args}')


def _check_uniform(args, name):
    _check_pair(args, name, 'uniform')
    if not args[0] <= args[1]:
        raise ValueError(f'perturbation {name!r}: uniform needs low <= high, got {args}')


def _check_normal(args, name):
    _check_pair(args, name, 'normal')
    if not args[1] >= 0.0:
        raise ValueError(f'perturbation {name!r}: normal needs std >= 0, got {args}')


def _check_integers(args, name):
    _check_pair(args, name, 'integers')
    if not (float(args[0]).is_integer() and float(args[1]).is_integer()
            and args[0] < args[1]):
        raise ValueError(f'perturbation {name!r}: integers needs whole low < high, got {args}')


def _check_choice(args, name):
    if not args:
        raise ValueError(f'perturbation {name!r}: choice needs at least one value')


#: Distribution name: (check of its arguments, draw).
DISTRIBUTIONS = {
    'uniform': (_check_uniform, _draw_uniform),
    'normal': (_check_normal, _draw_normal),
    'integers': (_check_integers, _draw_integers),
    'choice': (_check_choice, _draw_choice),
}


@dataclass(frozen=True)
class Perturbation:
    """One perturbed parameter: its name and distribution (``constant`` for a fixed value)."""

    name: str
    distribution: str
    args: Tuple[float, ...]

    def draw(self, seed: int, replicate: int) -> float:
        """Return the value of replicate ``replicate`` (deterministic)."""
        if self.distribution == 'constant':
            return self.args[0]
        stream = np.random.SeedSequence([seed, replicate, zlib.crc32(self.name.encode())])
        return DISTRIBUTIONS[self.distribution][1](np.random.default_rng(stream),
                                                   list(self.args))


def _perturbation(name: str, data: Any) -> Perturbation:
    if not isinstance(data, Mapping):
        return Perturbation(name, 'constant', (read_number(data, f'perturbation {name!r}'),))
    if len(data) != 1 or next(iter(data)) not in DISTRIBUTIONS:
        raise ValueError(f'perturbation {name!r}: give a number or one of '
                         f'{sorted(DISTRIBUTIONS)} with its arguments, got {dict(data)}')
    kind, args = next(iter(data.items()))
    if not isinstance(args, (list, tuple)):
        raise ValueError(f'perturbation {name!r}: {kind} needs a list of numbers, got {args!r}')
    args = [read_number(arg, f'perturbation {name!r} argument') for arg in args]
    DISTRIBUTIONS[kind][0](args, name)
    return Perturbation(name, kind, tuple(args))


def _overlay(data: Any, what: str, nodes: Mapping[str, Mapping]) -> Dict[str, Dict[str, Any]]:
    """Check an overlay {node: {flat.name: value}} against the params' nodes and names."""
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ValueError(f'{what}: an overlay is a map of node: {{parameter: value}}')
    overlay = {}
    for node, values in data.items():
        if node != ALL_CONTROLLERS and node not in nodes:
            raise ValueError(f'{what}: unknown node {node!r}; use one of '
                             f'{sorted([ALL_CONTROLLERS, *nodes])}')
        if not isinstance(values, Mapping):
            raise ValueError(f'{what}: {node} needs a map of parameter: value')
        overlay[str(node)] = {str(name): value for name, value in values.items()}
    return overlay


def apply_overlay(params: Mapping[str, Mapping[str, Any]],
                  overlay: Mapping[str, Mapping[str, Any]]) -> Dict[str, Dict[str, Any]]:
    """Return a copy of ``params`` with an overlay applied (``controllers`` = every axis)."""
    result = {node: dict(values) for node, values in params.items()}
    for node, values in overlay.items():
        targets = [node_name(axis) for axis in AXES] if node == ALL_CONTROLLERS else [node]
        for target in targets:
            result[target].update(values)
    return result


def _grid(name: str, data: Any, nodes: Mapping[str, Mapping]) -> Dict[str, Dict]:
    """Expand a grid into {contender name: overlay}."""
    if not isinstance(data, Mapping) or not isinstance(data.get('axes'), Mapping) \
            or not data['axes'] or set(data) - {'overlay', 'axes'}:
        raise ValueError(f'grid {name!r}: give axes: {{node.parameter: [values]}} and an '
                         f'optional overlay')
    base = _overlay(data.get('overlay'), f'grid {name!r}', nodes)
    axes = []
    for key, values in data['axes'].items():
        node, _, parameter = str(key).partition('.')
        if not parameter or not isinstance(values, list) or not values:
            raise ValueError(f'grid {name!r}: axis {key!r} needs node.parameter: [values]')
        _overlay({node: {}}, f'grid {name!r}', nodes)
        axes.append((node, parameter, values))
    contenders = {}
    for combination in itertools.product(*(values for _, _, values in axes)):
        overlay = {node: dict(values) for node, values in base.items()}
        labels = []
        for (node, parameter, _), value in zip(axes, combination):
            overlay.setdefault(node, {})[parameter] = value
            labels.append(f'{parameter.rsplit(".", 1)[-1]}={value}')
        contenders[f'{name}[{",".join(labels)}]'] = overlay
    return contenders


@dataclass(frozen=True)
class RunInputs:
    """Everything one run needs: its cell, replicate and perturbation values."""

    index: int
    scenario: str
    plant: str
    contender: str
    replicate: int
    perturbations: Dict[str, float]


@dataclass(frozen=True)
class CampaignSpec:
    """A parsed, checked campaign spec (see the module docstring for the YAML)."""

    name: str
    seed: int
    runs_per_cell: int
    scenarios: Tuple[str, ...]
    plants: Tuple[str, ...]
    contenders: Dict[str, Dict[str, Dict[str, Any]]]
    perturbations: Tuple[Perturbation, ...]
    duration: Optional[float]
    params_file: Optional[str]
    document: Dict[str, Any]

    @property
    def cells(self) -> List[Tuple[str, str, str]]:
        """Return the (scenario, plant, contender) cells in index order."""
        return list(itertools.product(self.scenarios, self.plants, self.contenders))

    @property
    def n_runs(self) -> int:
        """Return the number of runs of the campaign."""
        return len(self.cells) * self.runs_per_cell

    @property
    def fingerprint(self) -> str:
        """Return a hash of everything that decides the runs (their results' identity)."""
        text = json.dumps(self.document, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def run(self, index: int) -> RunInputs:
        """Return the inputs of run ``index`` (0 <= index < n_runs)."""
        if not (isinstance(index, int) and 0 <= index < self.n_runs):
            raise ValueError(f'run index must be in [0, {self.n_runs}), got {index!r}')
        cell, replicate = divmod(index, self.runs_per_cell)
        scenario, plant, contender = self.cells[cell]
        values = {p.name: p.draw(self.seed, replicate) for p in self.perturbations}
        return RunInputs(index, scenario, plant, contender, replicate, values)

    def params(self) -> Dict[str, Dict[str, Any]]:
        """Return the params file's contents (the shipped file when none is named)."""
        return load_params(self.params_file)


def _names(data: Any, what: str, known) -> Tuple[str, ...]:
    if not isinstance(data, list) or not data or not all(isinstance(x, str) for x in data):
        raise ValueError(f'{what} must be a non-empty list of names')
    unknown = [name for name in data if name not in known]
    if unknown:
        raise ValueError(f'unknown {what} {unknown}; valid: {sorted(known)}')
    if len(set(data)) != len(data):
        raise ValueError(f'{what} lists a name twice: {data}')
    return tuple(data)


def spec_from_dict(document: Mapping[str, Any], base: Optional[Path] = None) -> CampaignSpec:
    """
    Parse and check a spec document; ValueError naming the first problem.

    :param base: folder that a relative ``params_file`` is relative to.
    """
    if not isinstance(document, Mapping):
        raise ValueError('a campaign spec is a YAML map (see docs/campaigns.md)')
    unknown = set(document) - _SPEC_KEYS
    if unknown:
        raise ValueError(f'unknown spec keys {sorted(unknown)}; allowed {sorted(_SPEC_KEYS)}')
    missing = [key for key in _REQUIRED_KEYS if key not in document]
    if missing:
        raise ValueError(f'spec lacks {missing}')
    seed, runs = document['seed'], document['runs_per_cell']
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f'seed must be a whole number >= 0, got {seed!r}')
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ValueError(f'runs_per_cell must be a whole number >= 1, got {runs!r}')
    params_file = document.get('params_file')
    if params_file is not None:
        path = Path(params_file)
        params_file = str(path if path.is_absolute() or base is None else base / path)
    params = load_params(params_file)
    scenarios = _names(document['scenarios'], 'scenarios', load_scenario_table(
        Path(params_file).with_name('scenarios.yaml') if params_file else None))
    plants = _names(document['plants'], 'plants', PLANTS)
    contenders_data = document['contenders']
    if not isinstance(contenders_data, Mapping):
        raise ValueError('contenders must be a map of name: overlay')
    contenders = {str(name): _overlay(overlay, f'contender {name!r}', params)
                  for name, overlay in contenders_data.items()}
    grids = document.get('grids') or {}
    if not isinstance(grids, Mapping):
        raise ValueError('grids must be a map of name: {overlay, axes}')
    for name, grid in grids.items():
        expanded = _grid(str(name), grid, params)
        clash = set(expanded) & set(contenders)
        if clash:
            raise ValueError(f'grid {name!r} names contenders twice: {sorted(clash)}')
        contenders.update(expanded)
    if not contenders:
        raise ValueError('give at least one contender')
    perturbations_data = document.get('perturbations') or {}
    if not isinstance(perturbations_data, Mapping):
        raise ValueError('perturbations must be a map of parameter: distribution')
    initial_names = {INITIAL_PREFIX + name for name in SETPOINT_NAMES}
    plant_params = params[PLANT_NODE]
    for name in perturbations_data:
        if name not in initial_names and name not in plant_params:
            raise ValueError(f'perturbation {name!r} is neither a plant_simulator parameter '
                             f'nor one of {sorted(initial_names)}')
    perturbations = tuple(_perturbation(str(name), data)
                          for name, data in perturbations_data.items())
    duration = document.get('duration')
    if duration is not None:
        duration = read_number(duration, 'duration')
    return CampaignSpec(
        name=str(document['name']), seed=seed, runs_per_cell=runs, scenarios=scenarios,
        plants=plants, contenders=contenders, perturbations=perturbations,
        duration=duration, params_file=params_file, document=dict(document))


def load_spec(path: Path) -> CampaignSpec:
    """Read a spec file; ValueError naming the file and the problem."""
    path = Path(path)
    try:
        with open(path) as stream:
            document = read_yaml(stream)
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML: {error}') from None
    try:
        return spec_from_dict(document, base=path.parent)
    except ValueError as error:
        raise ValueError(f'{path}: {error}') from None
