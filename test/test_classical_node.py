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

"""The controller nodes fly the contender their parameters select (classical, continuous)."""

import os

from auv_mpc_ros.core.classical import DepthCascade, HeadingPid, SpeedPi
from auv_mpc_ros.core.continuous import ContinuousController
from auv_mpc_ros.core.controller import Controller
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.params import ParameterError
import pytest
from rclpy.parameter import Parameter


@pytest.mark.parametrize('axis, overrides, law', [
    ('speed', [], Controller),
    ('speed', [('controller.kind', 'classical')], SpeedPi),
    ('steering', [('controller.kind', 'classical')], HeadingPid),
    ('depth', [('controller.kind', 'classical')], DepthCascade),
    ('depth', [('mpc.form', 'continuous')], ContinuousController),
])
def test_node_builds_the_selected_law_and_steps_it(context, axis, overrides, law):
    node = ControllerNode(axis, namespace=f'/test_contender_{os.getpid()}', context=context,
                          parameter_overrides=[Parameter(name, value=value)
                                               for name, value in overrides])
    try:
        assert type(node.controller.controller) is law
        state = VehicleState(u=1.54, down=5.0, thrust=4.0)
        result = node.controller.step(state, {'speed': 1.0, 'steering': 0.5,
                                              'depth': 10.0}[axis])
        low, high = (node.params[f'limits.input_{end}'] for end in ('min', 'max'))
        assert low <= result.input <= high
    finally:
        node.destroy_node()


def test_node_names_an_unknown_law(context):
    with pytest.raises(ParameterError, match='controller.kind'):
        ControllerNode('depth', namespace=f'/test_contender_{os.getpid()}', context=context,
                       parameter_overrides=[Parameter('controller.kind', value='fuzzy')])
