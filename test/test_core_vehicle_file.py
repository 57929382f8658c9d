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

"""Vehicle files and the switchable physics terms of the 6-DOF plant."""

from dataclasses import replace
import json
import math
from pathlib import Path

from auv_mpc_ros import sim_cli
from auv_mpc_ros.core.actuators import ActuatorLimits
from auv_mpc_ros.core.autopilot import match_plant
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.identified_models import params_document
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.remus100 import (
    EQUATION_FIELDS, linearise, OceanCurrent, Remus100Parameters, Remus100Plant)
from auv_mpc_ros.core.vehicle import Commands, VehicleState
from auv_mpc_ros.core.vehicle_file import load_vehicle, VehicleFileError, vehicles_dir
import numpy as np
import pytest
import yaml

REFERENCE = Path(__file__).parent / 'data' / 'remus100_reference_trajectory.csv'
PARAMS = load_params()


def _reference_run(plant: Remus100Plant) -> np.ndarray:
    """Fly the manoeuvre of the reference file: 60 s of sine commands in a 3-D current."""
    plant.reset(VehicleState(u=1.54, thrust=plant.trim_thrust(1.54), down=5.0))
    rows = []
    for k in range(300):
        t = 0.2 * k
        commands = Commands(thrust=4.3 + 3.0 * math.sin(0.1 * t),
                            rudder=0.2 * math.sin(0.3 * t), stern_plane=0.15 * math.cos(0.2 * t))
        state = plant.step(commands, 0.2)
        if k % 5 == 4:
            rows.append(state.to_array())
    return np.array(rows)


CURRENT = OceanCurrent(speed=0.2, direction=1.0, vertical=0.01)


def test_default_switches_reproduce_the_recorded_trajectory_bit_for_bit():
    # The reference was recorded with the plant before the switches existed.
    expected = np.loadtxt(REFERENCE, delimiter=',')
    np.testing.assert_array_equal(_reference_run(Remus100Plant(current=CURRENT)), expected)


def test_remus100_file_is_todays_vehicle_and_flies_identically():
    vehicle = load_vehicle('remus100')
    assert vehicle.parameters == Remus100Parameters()
    assert vehicle.limits == ActuatorLimits()
    from_file = Remus100Plant(parameters=vehicle.parameters, limits=vehicle.limits,
                              current=CURRENT)
    np.testing.assert_array_equal(_reference_run(from_file),
                                  np.loadtxt(REFERENCE, delimiter=','))
    # The same by path and through make_plant.
    by_path = load_vehicle(vehicles_dir() / 'remus100.yaml')
    assert by_path == vehicle
    plant = make_plant({'plant': 'remus100', 'vehicle': str(vehicles_dir() / 'remus100.yaml')})
    assert plant.parameters == Remus100Parameters() and plant.limits == ActuatorLimits()


def test_munk_switch_removes_exactly_the_added_mass_parts():
    p = Remus100Parameters()
    off = dict(zip(EQUATION_FIELDS, replace(p, added_mass_coriolis=False).to_array()))
    on = dict(zip(EQUATION_FIELDS, p.to_array()))
    assert off['M_uw'] == pytest.approx(24.0 - 34.57)  # body and fin lift only
    assert off['N_uv'] == pytest.approx(-24.0 + 34.57)
    assert off['Y_ur'] == pytest.approx(6.15) and off['Z_uq'] == pytest.approx(-6.15)
    for name in ('X_wq', 'X_qq', 'X_vr', 'X_rr', 'Y_wp', 'Y_pq', 'Z_vp', 'Z_rp', 'M_vp', 'N_wp'):
        assert off[name] == pytest.approx(0.0, abs=1e-12), name
    for name in ('X_uu', 'Y_uv', 'Z_uw', 'Y_uudr', 'M_uuds', 'M_qq', 'X_udot'):
        assert off[name] == on[name]
    # The Munk moment makes remus100's depth model unstable; without it the pitch is stable
    # (apart from the depth integrator's pole at 0).
    assert np.sort(linearise(Remus100Plant())['depth'].eigenvalues().real)[-2] > 0.0
    stable = Remus100Plant(parameters=replace(p, added_mass_coriolis=False))
    assert np.sort(linearise(stable)['depth'].eigenvalues().real)[-2] < 0.0


def test_form_drag_and_fin_scale_switches():
    form = replace(Remus100Parameters(), hull_drag='form')
    assert form.surge_drag_coefficient() == pytest.approx(-6.11, abs=0.005)
    assert dict(zip(EQUATION_FIELDS, form.to_array()))['X_uu'] == form.surge_drag_coefficient()
    assert form.trim_thrust(1.54) == pytest.approx(16.1, abs=0.05)  # issue 8: 16.1 N needed
    half = dict(zip(EQUATION_FIELDS, replace(Remus100Parameters(),
                                             fin_lift_scale=0.5).to_array()))
    full = dict(zip(EQUATION_FIELDS, Remus100Parameters().to_array()))
    for name in ('Y_uudr', 'Z_uuds', 'M_uuds', 'N_uudr'):
        assert half[name] == 0.5 * full[name]
    # Prestero's fin parts (fin lift 9.64 kg/m at x_fin = -0.638 m) are halved too.
    assert half['Z_uw'] == pytest.approx(-28.6 + 0.5 * 9.64)
    assert half['M_uw'] == pytest.approx(24.0 + 0.5 * 6.15)
    assert half['M_uq'] == pytest.approx(-2.0 + 0.5 * 6.15 ** 2 / 9.64)
    assert half['N_ur'] == pytest.approx(-2.0 + 0.5 * 6.15 ** 2 / 9.64)
    assert half['Y_ur'] == pytest.approx(5.22 - 0.5 * 6.15)
    for name in ('X_uu', 'M_qq', 'N_rr', 'Y_vv', 'X_wq', 'M_rp'):
        assert half[name] == full[name]


def test_nomunk_file_has_the_second_implementations_numbers():
    vehicle = load_vehicle('remus100-nomunk')
    p = vehicle.parameters
    assert (p.added_mass_coriolis, p.fin_lift_scale, p.propulsion) == (False, 0.5, 'rpm')
    assert (p.propeller_a, p.propeller_b, p.rpm_time_constant) == (0.18, -1.11, 1.0)
    assert p.surge_drag_coefficient() == pytest.approx(-6.11, abs=0.005)
    # 920 rpm holds 1.54 m/s and 1525 rpm gives 2.55 m/s (Fossen's simulator).
    assert 60.0 * p.propeller_rpm(p.trim_thrust(1.54), 1.54) == pytest.approx(920.0, abs=2.0)
    assert p.top_speed() == pytest.approx(2.55, abs=0.01)
    assert vehicle.limits.thrust_max == pytest.approx(p.max_thrust())
    assert vehicle.limits.thrust_max == pytest.approx(44.26, abs=0.01)


def test_rpm_propeller_lags_one_second_and_trims():
    vehicle = load_vehicle('remus100-nomunk')
    plant = Remus100Plant(parameters=vehicle.parameters, limits=vehicle.limits)
    trim = plant.trim_thrust(1.54)
    plant.reset(VehicleState(u=1.54, thrust=trim))
    held = plant.step(Commands(thrust=trim), 20.0)
    assert held.u == pytest.approx(1.54, abs=1e-6) and held.thrust == pytest.approx(trim)
    p = vehicle.parameters
    plant.reset(VehicleState(u=1.54, thrust=trim))
    n0 = p.propeller_rpm(trim, 1.54)
    n1 = p.propeller_rpm(2.0 * trim, 1.54)
    after = plant.step(Commands(thrust=2.0 * trim), 1.0)
    # After one time constant the shaft has gone about 1 - 1/e of the way (speed barely moved).
    moved = (p.propeller_rpm(after.thrust, after.u) - n0) / (n1 - n0)
    assert 0.55 < moved < 0.7
    assert trim < after.thrust < 2.0 * trim


def test_controllers_follow_the_vehicle_limits_unless_told_not_to():
    params = {node: dict(values) for node, values in PARAMS.items()}
    params['plant_simulator']['vehicle'] = 'remus100-nomunk'
    matched = match_plant(params, 'remus100')
    assert matched['speed_controller']['limits.input_max'] == pytest.approx(44.26, abs=0.01)
    params['speed_controller']['limits.follow_vehicle'] = False
    assert match_plant(params, 'remus100')['speed_controller']['limits.input_max'] == 11.0


def test_sim_counts_violations_against_the_vehicles_limits(tmp_path):
    # The nomunk propeller gives 44 N; the speed MPC may use it, so 17 N is no violation.
    params = {node: dict(values) for node, values in PARAMS.items()}
    params['plant_simulator']['vehicle'] = 'remus100-nomunk'
    path = tmp_path / 'params.yaml'
    path.write_text(yaml.safe_dump(params_document(params)))
    assert sim_cli.main(['--scenario', 'paper-speed', '--params-file', str(path), '--out',
                         str(tmp_path / 'run'), '--no-plots', '--duration', '20']) == 0
    report = json.loads((tmp_path / 'run' / 'metrics.json').read_text())
    speed = report['metrics']['speed'] if 'metrics' in report else report['speed']
    assert speed['peak_input'] > 11.0 and speed['input_violations'] == 0


def _write(tmp_path, document) -> Path:
    path = tmp_path / 'vehicle.yaml'
    path.write_text(yaml.safe_dump(document))
    return path


def _shipped():
    return yaml.safe_load((vehicles_dir() / 'remus100.yaml').read_text())


@pytest.mark.parametrize('change, message', [
    (lambda d: d['parameters'].pop('I_yy'), 'parameters.I_yy: missing'),
    (lambda d: d['parameters'].update(I_qq={'value': 1.0, 'unit': 'kg'}),
     'parameters.I_qq: unknown field'),
    (lambda d: d['parameters']['mass'].update(unit='lb'), "parameters.mass: unit must be 'kg'"),
    (lambda d: d['parameters']['mass'].update(value='heavy'), 'parameters.mass: expected a float'),
    (lambda d: d['parameters']['hull_drag'].update(value='cubic'), 'hull_drag: expected'),
    (lambda d: d['parameters']['mass'].update(value=-1.0), 'mass, weight'),
    (lambda d: d['actuators']['fin_max'].update(unit='deg'), 'actuators.fin_max: unit must be'),
    (lambda d: d['parameters']['propulsion'].update(value='rpm'),
     'actuators.thrust_max: set by the propeller'),
    (lambda d: d.pop('actuators'), "no 'actuators' map"),
])
def test_bad_vehicle_file_is_one_error_naming_the_field(tmp_path, change, message):
    document = _shipped()
    change(document)
    with pytest.raises(VehicleFileError, match=message):
        load_vehicle(_write(tmp_path, document))


def test_missing_and_broken_vehicle_files(tmp_path):
    with pytest.raises(VehicleFileError, match='cannot read'):
        load_vehicle('no-such-vehicle')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('parameters: [unclosed')
    with pytest.raises(VehicleFileError, match='not valid YAML'):
        load_vehicle(broken)
    with pytest.raises(ValueError, match='no-such-vehicle'):
        make_plant({'plant': 'remus100', 'vehicle': 'no-such-vehicle'})
