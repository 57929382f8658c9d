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
The comparison of bench/bench_identify.py: which models it flies and how it compares them.

The identified-vs-shipped verdict of issue 9 is read off this comparison, so its
rules are tested: the exact models are the flown variant's own linearisation, and a
dive held at the pitch limit is not counted worse than one that stays below it.
"""

import math

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.identified_models import identified_model
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.remus100 import linearise
from bench_modules import load_bench
import numpy as np


def test_the_exact_models_are_the_linearisation_of_the_scaled_plant(tmp_path):
    # match_plant gives a vehicle the linearisation of its vehicle file, without the
    # hydrodynamic_scale: the exact row needs the plant's own.
    bench = load_bench('bench_identify')
    params = bench.variant_params(load_params(), 'scale 1.5')
    flown = bench.linearised_params(params, params['plant_simulator'], (1.0, 1.54),
                                    tmp_path / 'exact.yaml')
    depth = flown['depth_controller']
    assert depth['model.source'] == 'identified'
    assert depth['model.schedule_speeds'] == [1.0, 1.54]
    assert depth['model.actuator_time_constant'] == 0.1  # remus100's fin servo
    scaled = linearise(make_plant(params['plant_simulator']), 1.0)['depth']
    unscaled = linearise(make_plant({'plant': 'remus100'}), 1.0)['depth']
    model = identified_model(depth['model.identified_file'], 'depth', 1.0)
    np.testing.assert_allclose(model.A, scaled.A)
    np.testing.assert_allclose(model.B, scaled.B)
    assert not np.allclose(model.B, unscaled.B)


def test_a_dive_held_at_the_pitch_limit_is_no_worse_than_one_below_it(tmp_path):
    # scale 0.6: remus100's models overrate the stern plane, so the shipped MPC dives below
    # the pitch limit and settles later; the exact models hold the limit.  The comparison
    # counted that against them (max |pitch| compared smaller-is-better).
    bench = load_bench('bench_identify')
    params = bench.variant_params(load_params(), 'scale 0.6')
    shipped = bench.shipped_params(params, tmp_path)
    exact = bench.linearised_params(params, params['plant_simulator'], (1.54,),
                                    tmp_path / 'exact.yaml')
    exact['speed_controller'] = shipped['speed_controller']
    ours, theirs = (bench.fly(flown, 'paper-depth', 230.0) for flown in (exact, shipped))
    limit = math.degrees(params['depth_controller']['limits.pitch_max'])
    assert theirs[bench.PITCH] < ours[bench.PITCH] <= limit
    assert ours['depth settle s'] < theirs['depth settle s']
    assert ours[bench.PITCH_EXCESS] == theirs[bench.PITCH_EXCESS] == 0.0
    assert bench.no_worse(ours, theirs) == list(bench.COMPARED)


def test_a_pitch_beyond_the_limit_counts_by_its_excess():
    bench = load_bench('bench_identify')
    limit = math.radians(20.0)
    within, beyond = (bench.pitch_figures(np.radians([-5.0, angle, 3.0]), limit)
                      for angle in (-19.5, -20.25))
    assert within == {bench.PITCH: 19.5, bench.PITCH_EXCESS: 0.0}
    assert beyond[bench.PITCH] == 20.25
    assert math.isclose(beyond[bench.PITCH_EXCESS], 0.25)
    base = dict.fromkeys(bench.COMPARED, 1.0)
    assert bench.no_worse({**base, **within}, {**base, **beyond}) == list(bench.COMPARED)
    assert bench.PITCH_EXCESS not in bench.no_worse({**base, **beyond}, {**base, **within})
