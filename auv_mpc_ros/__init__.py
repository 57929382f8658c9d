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
auv_mpc_ros: a virtual AUV flown by decoupled Laguerre MPC on ROS 2.

Importing the package pins the BLAS and OpenMP thread pools to one thread
unless the environment says otherwise: every matrix here is small, and
multi-threaded OpenBLAS only spins threads that fight over the cores
(a headless run takes twice the CPU time with them).  It must happen
before numpy is first imported, so it is done here, first.
"""

import os

for _name in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_name, '1')
