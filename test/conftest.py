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
Test-session setup: keep DDS on this machine, make the ament index findable, private cache.

Runs before any test module imports rclpy, so every Context created in the
suite discovers peers on loopback only, in a domain private to this run.
"""

import atexit
import itertools
import os
import random
import shutil
import sys
import tempfile
from types import SimpleNamespace

import pytest

os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('ROS_DOMAIN_ID', str(random.SystemRandom().randint(1, 101)))
os.environ.setdefault('AMENT_PREFIX_PATH', sys.prefix)
# The autopilot cache of auv_mpc_sim (core/autopilot_cache.py): a fresh one per session,
# never the user's.
_CACHE = tempfile.mkdtemp(prefix='auv_mpc_ros_test_cache_')
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)
os.environ.setdefault('AUV_MPC_ROS_CACHE', _CACHE)

_namespaces = itertools.count()


@pytest.fixture
def context():
    """Give a test a private, initialised rclpy Context; shut down after the test."""
    import rclpy  # only once the environment above is set

    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        rclpy.shutdown(context=context)


@pytest.fixture
def ros(request, context):
    """
    Give a test a private rclpy Context with one SingleThreadedExecutor.

    ``ros.add(node)`` adds a node to the executor and destroys it after the test;
    ``ros.spin(predicate, timeout)`` spins until the predicate holds (bounded);
    ``ros.ns`` is a namespace unique to the test.
    """
    from rclpy.executors import SingleThreadedExecutor

    from auv_mpc_ros.nodes.node_process import spin_until

    executor = SingleThreadedExecutor(context=context)
    nodes = []
    namespace = f'/{request.module.__name__}_{os.getpid()}_{next(_namespaces)}'

    def add(node):
        nodes.append(node)
        executor.add_node(node)
        return node

    try:
        yield SimpleNamespace(context=context, executor=executor, add=add, ns=namespace,
                              nodes=nodes, spin=lambda predicate, timeout=10.0: spin_until(
                                  executor, predicate, timeout))
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
