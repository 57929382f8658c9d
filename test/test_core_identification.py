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

"""Identification: experiment, grey-box fit, bad data, the CLI and model.source identified."""

from dataclasses import replace
import math

from auv_mpc_ros import identify_cli
from auv_mpc_ros.core.autopilot import Autopilot, match_plant
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.greybox import predict, SUBSTEPS
from auv_mpc_ros.core.identification import (
    FitSettings, IdentificationError, Segment, speed_model_params)
from auv_mpc_ros.core.identification_experiment import (
    command_limits, Excitation, experiment_controllers, run_experiment, segments_from_csv)
from auv_mpc_ros.core.identification_fit import identify
from auv_mpc_ros.core.models import depth_model, steering_model
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.plotting import write_csv
from auv_mpc_ros.core.remus100 import linearise
from auv_mpc_ros.core.report import design_report
from auv_mpc_ros.core.simulation import run_scenario
from auv_mpc_ros.core.vehicle import STATE_FIELDS
import numpy as np
import pytest

PARAMS = load_params()


def _experiment(axes, duration=Excitation().duration, excitation=None, plant='remus100',
                clipped=False):
    """Fly the experiment of ``axes`` at 1.54 m/s (``clipped``: commands within the limits)."""
    vehicle = make_plant({**PARAMS['plant_simulator'], 'plant': plant})
    matched = match_plant(experiment_controllers(PARAMS), plant)
    excitation = excitation or Excitation(duration=duration)
    return vehicle, run_experiment(vehicle, Autopilot.from_params(matched), [1.54], axes,
                                   command_limits(matched) if clipped else None, excitation)


@pytest.fixture(scope='module')
def fin_fits():
    plant, segments = _experiment(('steering', 'depth'))
    return plant, segments, identify(segments)


def test_speed_fit_recovers_the_surge_model_and_thrust_lag():
    plant = make_plant(PARAMS['plant_simulator'])
    matched = match_plant(experiment_controllers(PARAMS), 'remus100')
    thrust = (matched['speed_controller']['limits.input_min'],
              matched['speed_controller']['limits.input_max'])
    segments = run_experiment(plant, Autopilot.from_params(matched), [1.0, 1.54], ('speed',),
                              {'speed': thrust}, Excitation(duration=200.0))
    fits = identify(segments)['speed']
    # The speed controller flies the drag, mass and the propeller lag identified.
    overlay = speed_model_params(fits, 0.1)
    assert overlay['model.drag_coefficient'] == pytest.approx(1.62, rel=0.03)
    assert overlay['model.mass'] == pytest.approx(31.41, rel=0.03)
    assert overlay['model.actuator_time_constant'] == pytest.approx(0.5, rel=0.05)
    fit = fits[1.54]
    # remus100: u' = -2 X_uu U / (m - X_u') u + (1 - t_p) / (m - X_u') T, thrust lag 0.5 s.
    assert fit.model.A[0, 0] == pytest.approx(-2 * 1.62 * 1.54 / 31.41, rel=0.03)
    assert fit.model.B[0, 0] == pytest.approx(0.9 / 31.41, rel=0.03)
    assert fit.actuator_time_constant == pytest.approx(0.5, rel=0.05)
    assert fit.output_fit >= 95.0


def test_fin_fits_recover_the_linearisation_and_predict_held_out_data(fin_fits):
    plant, _, fits = fin_fits
    linear = linearise(plant, 1.54)
    for axis in ('steering', 'depth'):
        fit = fits[axis][1.54]
        assert min(fit.fit.values()) >= 95.0, (axis, fit.fit)
        # Every entry within 5 % (it was 17 % / 52 % off: the slew limit never fitted,
        # the heel left out of the steering data, a set-point PRBS into the quadratic drag).
        np.testing.assert_allclose(fit.model.A, linear[axis].A, rtol=0.05, atol=1e-9)
        np.testing.assert_allclose(fit.model.B, linear[axis].B, rtol=0.05, atol=1e-9)
        assert fit.actuator_time_constant == pytest.approx(0.1, rel=0.1)  # the fin servo
        assert fit.actuator_rate == pytest.approx(0.5, rel=0.1)  # and its slew limit
        assert set(fit.intervals) >= {'A[1,1]', 'B[2]'}
    # The depth model is unstable as remus100's (the Munk moment).
    assert max(fits['depth'][1.54].poles.real) > 0.0


@pytest.mark.parametrize('seed', [1, 3])
def test_the_depth_fit_holds_on_other_excitation_seeds(seed):
    # The pitch damping q|q| is half the linear one at 0.01 rad/s, and the fin moves the
    # rate that much within a sample: interpolated between the samples instead of
    # simulated over the sub-steps, it took A[2,2] 7.9 % and 9.6 % off on these seeds.
    plant, segments = _experiment(('depth',), excitation=Excitation(seed=seed))
    fit = identify(segments)['depth'][1.54]
    linear = linearise(plant, 1.54)['depth']
    np.testing.assert_allclose(fit.model.A, linear.A, rtol=0.05, atol=1e-9)
    np.testing.assert_allclose(fit.model.B, linear.B, rtol=0.05, atol=1e-9)


def test_the_paper_linear_plant_is_recovered():
    # Its fins reach each command at once: the servo fit took the guessed 1 rad/s slew
    # limit, which the fin path then flew, and the sub-step inputs were the means of the
    # sub-steps' ends (half a sub-step late): the depth A[2,2] came out 960 % off.  It does
    # not roll: the steering fit stopped with "no excitation: p is constant".
    fits = identify(_experiment(('steering', 'depth'), plant='linear', clipped=True)[1])
    for axis, model in (('steering', steering_model()), ('depth', depth_model())):
        fit = fits[axis][1.54]
        assert fit.actuator_time_constant < 1e-3
        assert min(fit.fit.values()) >= 99.0, (axis, fit.fit)
        # atol: the paper's heave row has no pitch term (A[1,4] = 0; fitted -0.001)
        np.testing.assert_allclose(fit.model.A, model.A, rtol=0.05, atol=0.01)
        np.testing.assert_allclose(fit.model.B, model.B, rtol=0.05, atol=1e-9)
    assert set(fits['steering'][1.54].fit) == {'v', 'r', 'psi'}  # no roll states


def test_with_sensor_noise_the_fit_stays_in_the_right_basin():
    # From the one equation-error guess of noisy rates the fits went to 206 % (steering) and
    # 2387 % (depth) off; the 95 % intervals of 200 s of noisy data are some 25-70 %.  With
    # the 0.06 rad rudder dither the steering fit settled on an equivalent realisation
    # 16000 % off (right poles, worse cost) until each start was also fitted linear first.
    noisy = {**PARAMS['plant_simulator'], **identify_cli.shipped_noise(PARAMS)}
    params = {**PARAMS, 'plant_simulator': noisy}
    segments = run_experiment(make_plant(noisy), Autopilot.from_params(
        match_plant(experiment_controllers(params), 'remus100')), [1.54], ('steering', 'depth'))
    linear = linearise(make_plant(PARAMS['plant_simulator']), 1.54)
    for axis, fit in identify(segments).items():
        np.testing.assert_allclose(fit[1.54].model.A, linear[axis].A, rtol=0.4, atol=1e-9)
        np.testing.assert_allclose(fit[1.54].model.B, linear[axis].B, rtol=0.4, atol=1e-9)


def test_a_wrong_nominal_model_does_not_bend_informative_data(fin_fits):
    # The nominal (a start and the prior of the fit) from a vehicle 1.5x as heavy in every
    # hydrodynamic coefficient: noise-free data still give remus100's own model to 5 %.
    plant, segments, _ = fin_fits
    heavy = make_plant({**PARAMS['plant_simulator'], 'hydrodynamic_scale': 1.5})
    fits = identify(segments, nominal=lambda axis, speed: linearise(heavy, speed).get(axis))
    linear = linearise(plant, 1.54)
    for axis in ('steering', 'depth'):
        np.testing.assert_allclose(fits[axis][1.54].model.A, linear[axis].A, rtol=0.05,
                                   atol=1e-9)
        np.testing.assert_allclose(fits[axis][1.54].model.B, linear[axis].B, rtol=0.05,
                                   atol=1e-9)


def test_noisy_heave_data_keep_the_nominal_heave_row():
    # At 1 m/s the shipped sensor noise (0.01 m/s on w) buries the heave velocity: without
    # a nominal the fit took A[1,1] = +21 1/s (or -1500) that the other entries cancel, and
    # the MPC built on it flew the survey's 1 m/s leg in a stern-plane limit cycle (310
    # reversals, never settled).  The prior about the autopilot's model keeps that row.
    noisy = {**PARAMS['plant_simulator'], **identify_cli.shipped_noise(PARAMS), 'seed': 2}
    params = {**PARAMS, 'plant_simulator': noisy}
    segments = run_experiment(make_plant(noisy), Autopilot.from_params(
        match_plant(experiment_controllers(params), 'remus100')), [1.0], ('depth',),
        excitation=Excitation(seed=2))
    true = linearise(make_plant(PARAMS['plant_simulator']), 1.0)['depth']
    model = identify(segments, nominal=lambda axis, speed: true)['depth'][1.0].model
    np.testing.assert_allclose(model.A[0, :2], true.A[0, :2], rtol=0.5)
    assert model.B[0, 0] == pytest.approx(true.B[0, 0], rel=0.5)


def test_an_overflowing_trial_model_predicts_nothing_instead_of_failing():
    # A trial step of least_squares that overflows in one sample made lstsq raise 'SVD did
    # not converge' out of auv_mpc_identify --noise shipped --speeds 1.0 1.54.
    phi = np.full((2, 2), np.inf)
    gains = np.zeros((SUBSTEPS, 2, 2))
    measured = np.zeros((3, 5, 2))
    inputs = np.zeros((3, 4, SUBSTEPS, 1))
    assert np.isnan(predict(phi, gains, measured, inputs, np.ones(2))).all()


def test_a_stiff_slow_vehicle_keeps_its_stable_fast_mode():
    # hydrodynamic_scale 1.5 at 1 m/s: from one equation-error guess the fit settled on a
    # pole at +2.9 1/s for the true -1.32 (the windows' initial states hid it) and the MPC
    # built on it flew the survey to 56 deg of pitch.
    plant_params = {**PARAMS['plant_simulator'], 'hydrodynamic_scale': 1.5}
    params = {**PARAMS, 'plant_simulator': plant_params}
    matched = match_plant(experiment_controllers(params), 'remus100')
    fins = (matched['depth_controller']['limits.input_min'],
            matched['depth_controller']['limits.input_max'])
    segments = run_experiment(make_plant(plant_params), Autopilot.from_params(matched), [1.0],
                              ('depth',), {'depth': fins})
    poles = identify(segments)['depth'][1.0].poles
    true = np.sort_complex(linearise(make_plant(plant_params), 1.0)['depth'].eigenvalues())
    np.testing.assert_allclose(poles, true, atol=0.1)


def test_a_measured_fin_path_drives_the_fit():
    # Real time over ROS: the fin moves inside a sample as the commands arrive, and its
    # measured path replaces the servo's.  Here the true path (the plant sub-stepped).
    plant = make_plant(PARAMS['plant_simulator'])
    positions = []
    step = plant.step

    def sub_stepped(commands, period):
        for _ in range(SUBSTEPS):
            step(commands, period / SUBSTEPS)
            positions.append(plant.state.stern_plane)
    plant.step = sub_stepped
    autopilot = Autopilot.from_params(match_plant(experiment_controllers(PARAMS), 'remus100'))
    segment, = run_experiment(plant, autopilot, [1.54], ('depth',))
    moves = np.reshape(positions, (-1, SUBSTEPS))[-segment.commands.size:]
    path = np.column_stack([segment.states[:, STATE_FIELDS.index('stern_plane')], moves])
    fit = identify([replace(segment, actuator_path=path)])['depth'][1.54]
    servo = identify([segment])['depth'][1.54]  # the fitted servo's path: the same here
    np.testing.assert_allclose(fit.model.A, servo.model.A, rtol=0.05, atol=1e-9)
    np.testing.assert_allclose(fit.model.B, servo.model.B, rtol=0.05)
    # A wrong path (the fin a sample late) is seen: the fit is no longer the vehicle's.
    late = identify([replace(segment, actuator_path=np.roll(path, 1, axis=0))])['depth'][1.54]
    assert not np.allclose(late.model.B, servo.model.B, rtol=0.05)
    with pytest.raises(IdentificationError, match='actuator path'):
        replace(segment, actuator_path=path[:, :3])


def test_bad_data_gives_one_clear_error(fin_fits):
    _, segments, _ = fin_fits
    good = segments[0]
    broken = good.states.copy()
    broken[40, 7] = math.nan
    with pytest.raises(IdentificationError, match='non-finite state value at sample 40'):
        Segment(good.axis, good.speed, good.sample_time, broken, good.commands)
    constant = replace(good, commands=np.full_like(good.commands, 0.01))
    with pytest.raises(IdentificationError, match='no excitation'):
        identify([constant])
    short = replace(good, states=good.states[:60], commands=good.commands[:60])
    with pytest.raises(IdentificationError, match='too short'):
        identify([short])
    with pytest.raises(IdentificationError, match='no data'):
        identify([])


@pytest.mark.parametrize('name, value', [
    ('window', 1), ('holdout', 0.0), ('holdout', 1.0), ('min_windows', 0),
    ('warn_relative_ci', 0.0), ('passes', 0), ('prior_width', 0.0), ('prior_width', math.nan)])
def test_fit_settings_that_cannot_fit_are_refused_by_name(name, value):
    # Were accepted: passes 0 ended the fit in an UnboundLocalError, a prior width of 0 in
    # scipy's 'Residuals are not finite in the initial point'.
    with pytest.raises(ValueError, match=name):
        FitSettings(**{name: value})


def test_experiment_leaving_the_envelope_aborts():
    wild = Excitation(duration=60.0, setpoint_amplitude={'speed': 0.1, 'steering': 0.26,
                                                         'depth': 8.0})
    with pytest.raises(IdentificationError, match='experiment aborted .*depth'):
        _experiment(('depth',), excitation=wild)


def test_recorded_csv_becomes_segments(tmp_path):
    trajectory = run_scenario('paper-heading-step', duration=20.0)
    path = write_csv(trajectory, tmp_path / 'trajectory.csv')
    segments = segments_from_csv(path)
    assert [s.axis for s in segments] == ['speed', 'steering', 'depth']
    assert segments[0].sample_time == pytest.approx(0.2)
    assert segments[1].speed == pytest.approx(1.54, abs=0.05)
    np.testing.assert_allclose(segments[1].commands, trajectory.command('steering'), rtol=1e-8,
                               atol=1e-12)
    bad = tmp_path / 'bad.csv'
    bad.write_text('time,measured_u\n0.0,1.5\n0.2,1.5\n0.4,1.5\n')
    with pytest.raises(IdentificationError, match='missing column'):
        segments_from_csv(bad)


def test_recorded_commands_beyond_the_fin_limit_are_clipped(tmp_path):
    # An autopilot that asks for more than the fins travel (here the experiment unclipped,
    # on the linear plant whose fins saturate at 0.237 rad): the servo was fitted towards the
    # commands the fins never reached, and the held-out yaw rate fit was 93 %.
    segment, = _experiment(('steering',), plant='linear')[1]
    assert np.abs(segment.commands).max() > 0.25
    columns = ['time', 'command_rudder'] + [f'measured_{name}' for name in STATE_FIELDS]
    table = np.column_stack([np.arange(segment.commands.size) * segment.sample_time,
                             segment.commands, segment.states])
    path = tmp_path / 'saturated.csv'
    np.savetxt(path, table, delimiter=',', header=','.join(columns), comments='')
    limits = command_limits(match_plant(experiment_controllers(PARAMS), 'linear'))
    recorded = segments_from_csv(path, ('steering',), limits)
    assert np.abs(recorded[0].commands).max() == pytest.approx(0.237)
    fit = identify(recorded)['steering'][1.54]
    assert min(fit.fit.values()) >= 99.0, fit.fit
    np.testing.assert_allclose(fit.model.A, steering_model().A, rtol=0.05, atol=1e-9)


def test_cli_writes_a_params_file_the_autopilot_flies_with(tmp_path, capsys, ros):
    out = tmp_path / 'identified'
    code = identify_cli.main(['--axes', 'steering', '--speeds', '1.54', '--duration', '120',
                              '--hydrodynamic-scale', '1.2', '--out', str(out)])
    assert code == 0
    assert 'steering at 1.54 m/s' in capsys.readouterr().out
    for name in ('identified_models.yaml', 'identified_params.yaml', 'report.txt',
                 'report.json', 'steering.png'):
        assert (out / name).is_file(), name
    params = load_params(out / 'identified_params.yaml')
    assert params['plant_simulator']['hydrodynamic_scale'] == 1.2  # the vehicle identified
    steering = params['steering_controller']
    assert steering['model.source'] == 'identified'
    assert match_plant(params, 'remus100')['steering_controller']['model.source'] == 'identified'
    autopilot = Autopilot.from_params(match_plant(params, 'remus100'))
    model = autopilot.controllers['steering'].controller.model
    assert 'identified at 1.54' in model.description
    assert design_report(params)['steering']['discrete']['stable']
    # The ROS controller node takes the same file.
    from auv_mpc_ros.nodes.controller_node import ControllerNode
    node = ros.add(ControllerNode('steering', namespace=ros.ns, context=ros.context, cli_args=[
        '--ros-args', '--params-file', str(out / 'identified_params.yaml')]))
    assert node.get_parameter('model.source').value == 'identified'
    assert 'identified at 1.54' in node.controller.controller.model.description


def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / 'never'
    # A recorded step response: its held-out tail is steady flight, which excites nothing.
    steady = write_csv(run_scenario('paper-heading-step'), tmp_path / 'trajectory.csv')
    assert identify_cli.main(['--csv', str(steady), '--axes', 'steering', '--out',
                              str(out)]) == 1
    assert 'no excitation in the held-out steering data' in capsys.readouterr().err
    assert not out.exists()
    assert identify_cli.main(['--csv', str(tmp_path / 'missing.csv'), '--out', str(out)]) == 1
    error = capsys.readouterr().err
    assert error.startswith('auv_mpc_identify: error:') and error.count('\n') == 1
    assert not out.exists()
    assert identify_cli.main(['--vehicle', 'no-such-vehicle', '--out', str(out)]) == 1
    assert 'no-such-vehicle' in capsys.readouterr().err
    assert not out.exists()
