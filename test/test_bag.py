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


"""``--bag``: the run as a rosbag2 MCAP bag, read back with rosbags and rclpy's deserialiser."""

import itertools
import os
from pathlib import Path
import subprocess
import sys

from auv_mpc_ros import sim_cli
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

_namespaces = itertools.count()
TYPES = {'Odometry': Odometry, 'Float64': Float64, 'DiagnosticArray': DiagnosticArray,
         'Clock': Clock}


def read_bag(folder):
    """Return {topic: [(bag time ns, message)]} for the types the tests look at."""
    topics = {}
    with Reader(folder) as reader:
        files = list(Path(folder).glob('*.mcap'))
        assert len(files) == 1 and files[0].read_bytes()[:8] == b'\x89MCAP0\r\n'
        assert 'storage_identifier: mcap' in (Path(folder) / 'metadata.yaml').read_text()
        for connection, timestamp, data in reader.messages():
            kind = TYPES.get(connection.msgtype.rsplit('/', 1)[-1])
            message = deserialize_message(data, kind) if kind else data
            topics.setdefault(connection.topic, []).append((timestamp, message))
    return topics


def test_auv_mpc_sim_writes_the_run_as_a_bag(tmp_path, capsys):
    assert sim_cli.main(['--scenario', 'paper-depth', '--plant', 'linear', '--duration', '10',
                         '--out', str(tmp_path / 'out'), '--no-plots',
                         '--bag', str(tmp_path / 'bag')]) == 0
    topics = read_bag(tmp_path / 'bag')
    assert {'/auv/odom', '/auv/actuators', '/clock', '/diagnostics', '/auv/cmd/thrust',
            '/auv/cmd/rudder', '/auv/cmd/stern_plane', '/auv/setpoint/depth'} <= set(topics)
    odom = topics['/auv/odom']
    assert len(odom) == 50 and len(topics['/clock']) == 50
    times = np.array([t for t, _ in odom]) * 1e-9
    np.testing.assert_allclose(times, np.arange(50) * 0.2)
    table = np.genfromtxt(tmp_path / 'out' / 'trajectory.csv', delimiter=',', names=True)
    depth = np.array([-message.pose.pose.position.z for _, message in odom])
    np.testing.assert_allclose(depth, table['down'], atol=1e-9)  # REP 103: z up
    assert topics['/auv/setpoint/depth'][0][1].data == 100.0
    assert len(topics['/diagnostics']) == 10
    assert 'wrote' in capsys.readouterr().out


def test_an_existing_bag_folder_is_refused_before_the_run(tmp_path, capsys):
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag' / 'metadata.yaml').write_text('')
    assert sim_cli.main(['--scenario', 'paper-depth', '--bag', str(tmp_path / 'bag'),
                         '--out', str(tmp_path / 'out')]) == 2
    assert 'already exists' in capsys.readouterr().err
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('mode', [[], ['--processes']])
def test_the_launcher_records_the_topics(tmp_path, mode):
    folder = tmp_path / 'bag'
    process = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', *mode, '--plant', 'linear',
         '--depth', '5', '--duration', '4', '--quiet', '--bag', str(folder),
         '--namespace', f'/test_bag_{os.getpid()}_{next(_namespaces)}'],
        capture_output=True, text=True, timeout=180)
    assert process.returncode == 0, process.stderr
    topics = read_bag(folder)
    namespace = [t for t in topics if t.endswith('/odom')][0][:-len('/odom')]
    for name in ('odom', 'actuators', 'cmd/thrust', 'cmd/rudder', 'cmd/stern_plane',
                 'setpoint/depth'):
        assert f'{namespace}/{name}' in topics, (name, sorted(topics))
    assert '/clock' in topics and '/diagnostics' in topics
    stamps = {message.header.stamp.sec * 10**9 + message.header.stamp.nanosec
              for _, message in topics[f'{namespace}/odom']}
    # Every lockstep instant of the 4 s run, none lost (the plant does not wait for the
    # recorder: a recorder 10 deep lost a run of instants on a busy machine).
    assert set(range(0, 4 * 10**9, 2 * 10**8)) <= stamps, sorted(stamps)
    assert topics[f'{namespace}/setpoint/depth'][-1][1].data == 5.0
    # Lockstep bags run on sim time: a message with a header at its stamp.
    assert all(t == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
               for t, m in topics[f'{namespace}/odom'])
