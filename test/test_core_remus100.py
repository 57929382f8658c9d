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

"""The nonlinear REMUS 100 plant: equations, trim, dissipation, signs, actuators, environment."""

from dataclasses import fields, replace
import math
import os
import subprocess
import sys

from auv_mpc_ros.core.actuators import ActuatorLimits
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.linear_plant import LinearPlant
from auv_mpc_ros.core.models import depth_model, steering_model
from auv_mpc_ros.core.plant_base import NoiseStd, PlantDivergedError, SensorNoise
from auv_mpc_ros.core.plants import initial_state, make_plant
from auv_mpc_ros.core.remus100 import (comparison_table, linearise, OceanCurrent,
                                       parameter_table, Remus100Parameters, Remus100Plant)
from auv_mpc_ros.core.vehicle import Commands, VehicleState
import numpy as np
import pytest

U0 = 1.54
PRESTERO_BUOYANCY = 306.0


def _trimmed(plant, **fields_):
    return VehicleState(u=U0, thrust=plant.trim_thrust(U0), **fields_)


def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def test_derivative_matches_fossen_matrix_form_without_hydrodynamics():
    base = Remus100Parameters(x_g=0.01, y_g=-0.005, buoyancy=PRESTERO_BUOYANCY)
    dry = replace(base, **{f.name: 0.0 for f in fields(base) if f.metadata['hydro']})
    plant = Remus100Plant(parameters=dry, limits=ActuatorLimits(thrust_time_constant=0.0))
    state = VehicleState(roll=0.2, pitch=-0.3, yaw=1.1, u=1.3, v=-0.2, w=0.15, p=0.3, q=-0.2,
                         r=0.25, thrust=5.0)
    rate = plant.derivative(state, Commands(thrust=5.0))
    m, w_, b = dry.mass, dry.weight, dry.buoyancy
    r_g = np.array([dry.x_g, dry.y_g, dry.z_g])
    inertia = np.diag([dry.I_xx, dry.I_yy, dry.I_zz])
    nu1 = np.array([state.u, state.v, state.w])
    nu2 = np.array([state.p, state.q, state.r])
    coriolis = np.block([[m * _skew(nu2), -m * _skew(nu2) @ _skew(r_g)],
                         [m * _skew(r_g) @ _skew(nu2), -_skew(inertia @ nu2)]])
    phi, theta = state.roll, state.pitch
    restoring = np.array([
        (w_ - b) * np.sin(theta),
        -(w_ - b) * np.cos(theta) * np.sin(phi),
        -(w_ - b) * np.cos(theta) * np.cos(phi),
        -r_g[1] * w_ * np.cos(theta) * np.cos(phi) + r_g[2] * w_ * np.cos(theta) * np.sin(phi),
        r_g[2] * w_ * np.sin(theta) + r_g[0] * w_ * np.cos(theta) * np.cos(phi),
        -r_g[0] * w_ * np.cos(theta) * np.sin(phi) - r_g[1] * w_ * np.sin(theta)])
    thrust = np.array([(1.0 - dry.thrust_deduction) * 5.0, 0, 0, 0, 0, 0])
    nu = np.concatenate([nu1, nu2])
    expected = np.linalg.solve(dry.mass_matrix(), thrust - coriolis @ nu - restoring)
    np.testing.assert_allclose(rate[6:12], expected, rtol=1e-12, atol=1e-12)
    c, s = np.cos, np.sin
    psi = state.yaw
    rotation = np.array([
        [c(psi) * c(theta), -s(psi) * c(phi) + c(psi) * s(theta) * s(phi),
         s(psi) * s(phi) + c(psi) * c(phi) * s(theta)],
        [s(psi) * c(theta), c(psi) * c(phi) + s(phi) * s(theta) * s(psi),
         -c(psi) * s(phi) + s(theta) * s(psi) * c(phi)],
        [-s(theta), c(theta) * s(phi), c(theta) * c(phi)]])
    np.testing.assert_allclose(rate[0:3], rotation @ nu1, rtol=1e-12)
    euler_rates = np.array([[1.0, s(phi) * np.tan(theta), c(phi) * np.tan(theta)],
                            [0.0, c(phi), -s(phi)],
                            [0.0, s(phi) / c(theta), c(phi) / c(theta)]]) @ nu2
    np.testing.assert_allclose(rate[3:6], euler_rates, rtol=1e-12)


def test_neutral_trim_flies_straight_and_level_at_nominal_speed():
    plant = Remus100Plant()
    trim = plant.trim_thrust(U0)
    assert trim == pytest.approx(1.62 * U0 ** 2 / 0.9)
    assert trim == pytest.approx(4.27, abs=0.01)
    plant.reset(_trimmed(plant, yaw=0.5, down=20.0))
    for _ in range(10):
        state = plant.step(Commands(thrust=trim), 100.0)
    assert state.u == pytest.approx(U0, abs=1e-9)
    assert (state.down, state.pitch, state.yaw, state.roll) == (20.0, 0.0, 0.5, 0.0)
    assert math.hypot(state.north, state.east) == pytest.approx(U0 * 1000.0, rel=1e-9)


def test_positive_buoyancy_drifts_slowly_at_first_then_the_munk_moment_takes_over():
    # Prestero's +7 N: w' = -7/(m - Z_w') starts a climb; the Munk moment of that
    # heave noses the vehicle down (the depth dynamics are open-loop unstable),
    # so with zero fins it ends in a steady dive (pitch about -26 deg, 0.67 m/s).
    plant = Remus100Plant(parameters=Remus100Parameters(buoyancy=PRESTERO_BUOYANCY))
    trim = plant.trim_thrust(U0)
    plant.reset(_trimmed(plant))
    state = plant.step(Commands(thrust=trim), 1.0)
    assert abs(state.down) < 0.05 and abs(state.pitch) < math.radians(3.0)
    assert state.u == pytest.approx(U0, abs=0.01)
    state = plant.step(Commands(thrust=trim), 299.0)
    assert math.radians(-35.0) < state.pitch < math.radians(-15.0)
    assert state.down > 20.0 and 0.5 < state.u < 0.9


def test_zero_thrust_speed_decays_as_quadratic_drag_predicts():
    # With z_g = 0 surge is decoupled and u(t) = u0 / (1 + k u0 t) exactly; with
    # Prestero's z_g the deceleration also swings the vehicle like a pendulum.
    limits = ActuatorLimits(thrust_time_constant=0.0)
    times = np.arange(1, 61, dtype=float)
    speeds = {}
    for z_g in (0.0, Remus100Parameters().z_g):
        plant = Remus100Plant(parameters=Remus100Parameters(z_g=z_g), limits=limits)
        plant.reset(VehicleState(u=U0))
        speeds[z_g] = np.array([plant.step(Commands(thrust=0.0), 1.0).u for _ in times])
        assert np.all(np.diff(speeds[z_g]) < 0.0)
    p = Remus100Parameters()
    decay = -p.X_uu / (p.mass - p.X_udot)
    analytic = U0 / (1.0 + decay * U0 * times)
    np.testing.assert_allclose(speeds[0.0], analytic, rtol=1e-9)
    np.testing.assert_allclose(speeds[p.z_g], analytic, rtol=0.01)


def test_mechanical_energy_is_dissipated_with_zero_thrust():
    plant = Remus100Plant(limits=ActuatorLimits(thrust_time_constant=0.0))
    p = plant.parameters
    mass = p.mass_matrix()
    plant.reset(VehicleState(u=1.2, v=0.1, w=-0.1, p=0.2, q=0.1, r=-0.1, roll=0.1, pitch=0.05))
    energy = np.empty(400)
    for k in range(energy.size):
        state = plant.step(Commands(thrust=0.0), 0.25)
        nu = state.to_array()[6:12]
        energy[k] = 0.5 * nu @ mass @ nu + p.z_g * p.weight * (
            1.0 - math.cos(state.roll) * math.cos(state.pitch))
    assert np.all(np.diff(energy) <= 1e-12)
    assert energy[-1] < 0.02 * energy[0]


def test_positive_stern_plane_pitches_nose_down_and_the_vehicle_dives():
    plant = Remus100Plant()
    trim = plant.trim_thrust(U0)
    plant.reset(_trimmed(plant))
    state = plant.step(Commands(thrust=trim, stern_plane=0.05), 1.0)
    assert state.stern_plane > 0.0 and state.q < 0.0 and state.pitch < 0.0
    state = plant.step(Commands(thrust=trim, stern_plane=0.05), 2.0)
    assert state.down > 0.1


def test_positive_rudder_yaws_to_port():
    plant = Remus100Plant()
    trim = plant.trim_thrust(U0)
    plant.reset(_trimmed(plant))
    state = plant.step(Commands(thrust=trim, rudder=0.05), 2.0)
    assert state.rudder > 0.0 and state.r < 0.0 and state.yaw < 0.0 and state.east < 0.0


def test_fins_saturate_slew_and_lag():
    plant = Remus100Plant()
    plant.reset(_trimmed(plant))
    trim = plant.trim_thrust(U0)
    state = plant.step(Commands(thrust=trim, rudder=1.0, stern_plane=0.2), 0.1)
    # 0.5 rad/s slew limit: 0.05 rad in 0.1 s, whatever the command.
    assert state.rudder == pytest.approx(0.05, abs=1e-9)
    assert state.stern_plane == pytest.approx(0.05, abs=1e-9)
    state = plant.step(Commands(thrust=trim, rudder=1.0, stern_plane=-1.0), 3.0)
    assert state.rudder == pytest.approx(0.237, abs=1e-9)
    assert state.stern_plane == pytest.approx(-0.237, abs=1e-9)
    free_slew = Remus100Plant(limits=ActuatorLimits(fin_rate_max=math.inf))
    free_slew.reset(_trimmed(free_slew))
    state = free_slew.step(Commands(thrust=trim, rudder=0.01), 0.1)
    assert state.rudder == pytest.approx(0.01 * (1.0 - math.exp(-1.0)), rel=1e-6)


def test_thrust_is_limited_and_lags():
    plant = Remus100Plant()
    plant.reset(VehicleState(u=U0))
    state = plant.step(Commands(thrust=5.0), 0.5)
    assert state.thrust == pytest.approx(5.0 * (1.0 - math.exp(-1.0)), rel=1e-6)
    state = plant.step(Commands(thrust=50.0), 20.0)
    assert state.thrust == pytest.approx(11.0, abs=1e-6)
    state = plant.step(Commands(thrust=-5.0), 20.0)
    assert state.thrust == pytest.approx(0.0, abs=1e-6)
    instant = Remus100Plant(limits=ActuatorLimits(fin_time_constant=0.0, fin_rate_max=math.inf,
                                                  thrust_time_constant=0.0))
    instant.reset(VehicleState(u=U0))
    state = instant.step(Commands(thrust=20.0, rudder=0.1, stern_plane=-0.5), 0.01)
    assert (state.thrust, state.rudder, state.stern_plane) == (11.0, 0.1, -0.237)


def test_vehicle_drifts_with_the_current():
    current = OceanCurrent(speed=0.3, direction=math.pi / 2.0, vertical=0.05)
    plant = Remus100Plant(current=current, limits=ActuatorLimits(thrust_time_constant=0.0))
    plant.reset(VehicleState(v=0.3, w=0.05))
    state = plant.step(Commands(thrust=0.0), 100.0)
    assert state.east == pytest.approx(30.0, rel=1e-9)
    assert state.down == pytest.approx(5.0, rel=1e-9)
    assert abs(state.north) < 1e-9
    still = Remus100Plant(current=OceanCurrent(speed=0.5))
    still.reset(VehicleState())
    state = still.step(Commands(thrust=0.0), 200.0)
    assert 0.4 < state.u < 0.5 and state.north > 50.0


def test_current_is_galilean_a_manoeuvre_in_moving_water_is_the_still_one_carried_along():
    flow = OceanCurrent(speed=0.4, direction=2.0, vertical=-0.05)
    still = Remus100Plant()
    moving = Remus100Plant(current=flow)
    start = VehicleState(roll=0.1, pitch=-0.05, yaw=0.7, u=1.4, v=0.05, w=-0.03, p=0.05,
                         q=0.02, r=-0.1, thrust=4.0)
    still.reset(start)
    carried = start.to_array()
    carried[6:9] += _body(start) @ flow.ned()
    moving.reset(VehicleState.from_array(carried))
    for k in range(40):
        commands = Commands(thrust=5.0, rudder=0.1 * math.sin(0.3 * k), stern_plane=0.05)
        a = still.step(commands, 0.5)
        b = moving.step(commands, 0.5)
    np.testing.assert_allclose(b.to_array()[:3], a.to_array()[:3] + flow.ned() * 20.0,
                               atol=1e-6)
    np.testing.assert_allclose(b.to_array()[3:6], a.to_array()[3:6], atol=1e-8)
    np.testing.assert_allclose(b.to_array()[6:9], a.to_array()[6:9] + _body(a) @ flow.ned(),
                               atol=1e-8)
    np.testing.assert_allclose(b.to_array()[9:], a.to_array()[9:], atol=1e-8)


def _body(state):
    """NED-to-body rotation matrix (transpose of R_zyx) at the state's Euler angles."""
    c, s = np.cos, np.sin
    phi, theta, psi = state.roll, state.pitch, state.yaw
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c(phi), -s(phi)], [0.0, s(phi), c(phi)]])
    ry = np.array([[c(theta), 0.0, s(theta)], [0.0, 1.0, 0.0], [-s(theta), 0.0, c(theta)]])
    rz = np.array([[c(psi), -s(psi), 0.0], [s(psi), c(psi), 0.0], [0.0, 0.0, 1.0]])
    return (rz @ ry @ rx).T


def test_same_seed_same_trajectory_other_seed_other_noise():
    std = NoiseStd(position=0.2, angle=0.01, linear_velocity=0.02, angular_velocity=0.005)

    def run(seed):
        plant = Remus100Plant(noise=SensorNoise(std, seed=seed))
        plant.reset(_trimmed(plant))
        truth, measured = [], []
        for k in range(20):
            measured.append(plant.measure())
            truth.append(plant.step(Commands(thrust=4.0, rudder=0.02 * math.sin(k),
                                             stern_plane=0.01), 0.2))
        return truth, measured

    truth_a, measured_a = run(3)
    truth_b, measured_b = run(3)
    truth_c, measured_c = run(4)
    assert truth_a == truth_b and measured_a == measured_b
    assert truth_c == truth_a and measured_c != measured_a


def test_hydrodynamic_scale_changes_the_response():
    nominal = Remus100Plant()
    heavy = Remus100Plant(hydrodynamic_scale=1.5)
    assert heavy.trim_thrust(U0) == pytest.approx(1.5 * nominal.trim_thrust(U0))
    assert heavy.parameters.mass == nominal.parameters.mass
    rates = []
    for plant in (nominal, heavy):
        plant.reset(_trimmed(plant))
        rates.append(plant.step(Commands(thrust=plant.trim_thrust(U0), rudder=0.05), 2.0).r)
    assert rates[0] < 0.0 and rates[1] < 0.0 and abs(rates[0] - rates[1]) > 0.01
    with pytest.raises(ValueError, match='hydrodynamic_scale'):
        Remus100Plant(hydrodynamic_scale=0.0)


def test_pitch_near_ninety_degrees_stops_with_an_error():
    plant = Remus100Plant()
    plant.reset(VehicleState(u=U0, pitch=math.radians(87.0), q=1.0))
    with pytest.raises(PlantDivergedError, match='pitch'):
        plant.step(Commands(), 1.0)
    assert abs(plant.state.pitch) <= math.radians(89.0)
    assert 0.0 < plant.time < 1.0


def test_linearisation_has_the_paper_sign_pattern_and_magnitudes():
    models = linearise(Remus100Plant())
    print('\n' + comparison_table(models))
    # Hand-derived force derivatives (columns: states, then the fin) through
    # the full mass matrix, which couples sway-roll and surge-heave-pitch.
    p = Remus100Parameters()
    u, m = U0, p.mass
    forces = {
        'steering': np.array([[0.0, p.Y_uv * u, 0.0, 0.0, 0.0, p.N_uv * u],
                              [0.0, (p.Y_ur - m) * u, 0.0, m * p.z_g * u, 0.0, p.N_ur * u],
                              [0.0] * 6,
                              [0.0, p.Y_uudr * u * u, 0.0, 0.0, 0.0, p.N_uudr * u * u]]).T,
        'depth': np.array([[0.0, 0.0, p.Z_uw * u, 0.0, p.M_uw * u, 0.0],
                           [0.0, 0.0, (p.Z_uq + m) * u, 0.0, p.M_uq * u, 0.0],
                           [0.0] * 6,
                           [0.0, 0.0, 0.0, 0.0, -p.z_g * p.weight, 0.0],
                           [0.0, 0.0, p.Z_uuds * u * u, 0.0, p.M_uuds * u * u, 0.0]]).T,
    }
    rows = {'steering': [1, 5], 'depth': [2, 4]}
    for name, paper in (('steering', steering_model()), ('depth', depth_model())):
        ours = models[name]
        assert ours.state_names == paper.state_names
        expected = np.linalg.solve(p.mass_matrix(), forces[name])[rows[name]]
        # atol: a central difference of N_rr r|r| at r = 0 returns N_rr h, not 0.
        np.testing.assert_allclose(ours.A[:2], expected[:, :-1], atol=5e-6)
        np.testing.assert_allclose(ours.B[:2, 0], expected[:, -1], atol=5e-6)
        np.testing.assert_allclose(ours.A[2:], paper.A[2:], atol=1e-6)
        for theirs, mine in zip(np.append(paper.A, paper.B), np.append(ours.A, ours.B)):
            if abs(theirs) > 1e-9:
                assert np.sign(mine) == np.sign(theirs)
                assert 0.1 < mine / theirs < 10.0
    # Both remus100 subsystems are open-loop unstable (Munk moment): one real
    # positive eigenvalue in yaw, a complex pair in heave-pitch.
    assert max(models['steering'].eigenvalues().real) > 0.5
    assert max(models['depth'].eigenvalues().real) > 0.3


def test_parameter_table_lists_every_parameter_with_its_source():
    table = parameter_table()
    for f in fields(Remus100Parameters):
        assert f'| {f.name} |' in table
    assert 'Prestero' in table


def test_make_plant_builds_either_plant_from_the_params_file():
    params = load_params()
    plant_params = params['plant_simulator']
    plant = make_plant(plant_params)
    assert isinstance(plant, Remus100Plant) and plant.dt == plant_params['integration_step']
    assert plant.parameters.buoyancy == plant.parameters.weight + plant_params['net_buoyancy']
    state = initial_state(plant_params, plant)
    assert state.u == plant_params['initial.speed']
    assert state.thrust == pytest.approx(plant.trim_thrust(plant_params['initial.speed']))
    buoyant = make_plant({**plant_params, 'net_buoyancy': 7.0})
    assert buoyant.parameters.buoyancy == pytest.approx(PRESTERO_BUOYANCY)
    linear = make_plant({**plant_params, 'plant': 'linear'}, params['speed_controller'])
    assert isinstance(linear, LinearPlant)
    damping = params['speed_controller']['model.damping']
    assert linear.trim_thrust(1.0) == pytest.approx(damping / 0.9)
    with pytest.raises(ValueError, match="valid choices: \\['linear', 'remus100'\\]"):
        make_plant({**plant_params, 'plant': 'submarine'})


def test_rk4_converges_at_fourth_order():
    limits = ActuatorLimits(fin_rate_max=math.inf)
    finals = {}
    for dt in (0.04, 0.02, 0.01):
        plant = Remus100Plant(dt=dt, limits=limits)
        plant.reset(_trimmed(plant))
        for k in range(50):
            state = plant.step(Commands(thrust=4.0 + math.sin(0.1 * k),
                                        rudder=0.1 * math.sin(0.07 * k),
                                        stern_plane=0.05 * math.cos(0.09 * k)), 0.2)
        finals[dt] = state.to_array()
    coarse = np.max(np.abs(finals[0.04] - finals[0.01]))
    fine = np.max(np.abs(finals[0.02] - finals[0.01]))
    # Richardson: the error ratio of dt 0.04 vs 0.02 (both against 0.01) is 17 for 4th order.
    assert 0.0 < fine < 1e-6 and coarse / fine > 10.0


#: Run in a fresh interpreter, where nothing has loaded the compiled plants yet.
_LOADED_AT_CONSTRUCTION = """
from auv_mpc_ros.core import linear_plant, remus100
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import build_closed_loop, simulate
for name, kernel in (('linear', linear_plant.integrate_linear), ('remus100', remus100.integrate)):
    assert not kernel.signatures, name
    plant, autopilot, _ = build_closed_loop(load_params(), name)
    loaded = list(kernel.signatures)
    simulate(plant, autopilot, load_scenario('paper-depth', name), duration=1.0)
    print(name, len(loaded), list(kernel.signatures) == loaded)
"""


def test_the_compiled_integrator_is_loaded_with_the_plant_not_in_the_timed_loop():
    # The real-time factor of a run is the loop's; numba's one-off load of the compiled
    # integrator (~0.2 s a process, more than the loop of a 300 s run) must happen before.
    # (numba's JIT: the kernels built ahead of time have no load to speak of.)
    process = subprocess.run([sys.executable, '-c', _LOADED_AT_CONSTRUCTION],
                             capture_output=True, text=True, timeout=300,
                             env={**os.environ, 'AUV_MPC_ROS_JIT': '1'})
    assert process.returncode == 0, process.stderr
    assert process.stdout.split('\n')[:2] == ['linear 1 True', 'remus100 1 True']
