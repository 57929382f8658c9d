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
The launcher's mission node: it publishes the set points and logs the run.

One row per control instant, in the columns of
:mod:`auv_mpc_ros.core.trajectory_log` (as the headless simulator logs them).
"""

from dataclasses import replace
import functools
import math
import time
from typing import Optional, Sequence, Tuple

from auv_mpc_ros.core.autopilot import AXES, COMMAND_FIELDS
from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.core.scenarios import AxisSchedule, Scenario, Schedule, SETPOINT_NAMES
from auv_mpc_ros.core.simulation import Trajectory
from auv_mpc_ros.core.trajectory_log import empty_log, grown, head
from auv_mpc_ros.core.vehicle import Setpoints, STATE_FIELDS
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.conversions import NANOSECONDS
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from auv_mpc_ros.nodes.state_halves import Half, Joined, StateHalves
from auv_mpc_ros.nodes.step_result import step_values
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

#: Steady seconds between two looks at the set points' readers before the state subscriptions.
_READERS_POLL = 0.01
_NO_WAIT = Duration(seconds=0)


def held_scenario(initial: Setpoints, setpoints: Setpoints, duration: float) -> Scenario:
    """Return a scenario that holds ``setpoints`` from t = 0, starting from ``initial``."""
    return Scenario(name='held', duration=duration, initial=initial,
                    schedule=Schedule(*(AxisSchedule.constant(getattr(setpoints, name))
                                        for name in SETPOINT_NAMES)),
                    description='set points held from the command line')


def status_line(t: float, state: np.ndarray, setpoints: np.ndarray) -> str:
    """Format the status line: time, depth, heading, speed against their set points."""
    value = dict(zip(STATE_FIELDS, state))
    target = dict(zip(SETPOINT_NAMES, setpoints))
    return (f't {t:8.1f} s | depth {value["down"]:7.2f} / {target["depth"]:6.2f} m | '
            f'heading {math.degrees(value["yaw"]):7.2f} / {math.degrees(target["heading"]):7.2f}'
            f' deg | speed {value["u"]:5.2f} / {target["speed"]:4.2f} m/s')


class Mission(Node):
    """
    Publishes the set points of a scenario and logs the run, one row per control instant.

    Row k holds t_k = k Ts, the true and measured state, the set points the
    controllers flew (also those from another publisher), the commands held
    over [t_k, t_k + Ts) and the controllers' step results, as
    :func:`~auv_mpc_ros.core.simulation.simulate` logs them.  In-process in
    lockstep, :meth:`on_instant` runs as the plant's instant hook: it logs row
    k - 1 from the nodes themselves and publishes the set points of t_k before
    the state of t_k goes out.  Otherwise (``from_topics``) the log is read
    from the topics: the measured state only (``state`` = ``measured``); in
    lockstep the commands and results from the controllers' ``step/<axis>``
    topics (stamped with their instant) and the set points of t_(k+1) go out
    once the three results of t_k are in, just before the plant integrates (so, across processes, a
    set-point change may reach the controllers one period late); in real time
    the latest commands and :meth:`publish_setpoints` is called by the
    launcher with the elapsed time.

    :param scenario: schedule, initial condition and duration.
    :param control_period: Ts (s).
    :param capacity: rows to preallocate (grows by doubling for open-ended runs).
    :param lockstep: the plant runs in lockstep (one odom per instant).
    :param from_topics: log from the topics instead of :meth:`on_instant`.
    :param setpoint_readers: in lockstep from the topics, the readers each set-point
        publisher waits for (and their acknowledgement of the set points) before the
        mission subscribes to the plant's odometry: the
        plant (waiting for its ``lockstep_subscribers``) starts once the controllers
        of the other processes have their first set points (discovery can take seconds).
    """

    def __init__(self, scenario: Scenario, control_period: float, capacity: int,
                 lockstep: bool = True, from_topics: bool = False,
                 namespace: str = qos.NAMESPACE, setpoint_readers: int = 0, **kwargs):
        """Create the set-point publishers, the log and, if ``from_topics``, the subscriptions."""
        super().__init__('mission', namespace=namespace, start_parameter_services=False,
                         **kwargs)
        self.scenario = scenario
        self.control_period = control_period
        self.lockstep = lockstep
        self._from_topics = from_topics
        self._setpoint_publishers = {
            axis: self.create_publisher(Float64, qos.SETPOINT_TOPICS[axis], qos.SETPOINT_QOS)
            for axis in AXES}
        self._published: Optional[Setpoints] = None
        # Real time: the set point each controller last said it flies (NaN before it said).
        self._flown = np.full(len(AXES), math.nan)
        # Rows never seen (a lagging subscriber loses samples) stay NaN.
        self._log = empty_log(capacity)
        self._answered = np.zeros((capacity, len(AXES)), dtype=bool)
        self._time = np.arange(capacity) * control_period
        self._published_time = -math.inf
        self.rows = 0           # rows opened
        self.complete = 0       # rows fully logged
        self.final_state: Optional[np.ndarray] = None
        self._first_row_wall: Optional[float] = None
        self._end_wall: Optional[float] = None
        self._odom_stamp = -1
        self._first_stamp: Optional[int] = None
        # The two halves of an instant may come in either order, and (with a backlog)
        # after the odometry of the next one: they are joined by stamp.
        self._halves = StateHalves()
        if from_topics:
            self.create_subscription(JointState, qos.ACTUATORS_TOPIC, self._on_actuators,
                                     qos.LOG_QOS)
            for j, axis in enumerate(AXES):
                if not lockstep:
                    self.create_subscription(
                        Float64, qos.COMMAND_TOPICS[axis],
                        functools.partial(self._on_command, j), qos.COMMAND_QOS)
                self.create_subscription(Float64MultiArray, qos.STEP_TOPICS[axis],
                                         functools.partial(self._on_step, j), qos.STEP_LOG_QOS)
        self.publish_setpoints(0.0)
        self._setpoint_readers = setpoint_readers if lockstep else 0
        self._odom_timer = None
        if from_topics and not self._subscribe_odom():
            self._odom_timer = self.create_timer(_READERS_POLL, self._subscribe_odom,
                                                 clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _subscribe_odom(self) -> bool:
        """Subscribe to odom once the set points have reached their readers."""
        # Matched is not enough: a late joiner's latched sample follows a heartbeat.  The
        # actuators subscription is older: announced to the plant before this one.
        if any(publisher.get_subscription_count() < self._setpoint_readers
               or not publisher.wait_for_all_acked(_NO_WAIT)
               for publisher in self._setpoint_publishers.values()):
            return False
        if self._odom_timer is not None:
            self._odom_timer.cancel()
        self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom, qos.LOG_QOS)
        return True

    def publish_setpoints(self, t: float) -> None:
        """Publish the scheduled set points of ``t`` (s) that changed; never back in time."""
        if t <= self._published_time:
            return  # sampled already (in lockstep twice per instant: on results and on state)
        self._published_time = t
        setpoints = self.scenario.schedule.at(t)
        for name in SETPOINT_NAMES:
            value = getattr(setpoints, name)
            if self._published is None or getattr(self._published, name) != value:
                self._setpoint_publishers[qos.SETPOINT_AXES[name]].publish(Float64(data=value))
        self._published = setpoints

    def on_instant(self, plant: PlantSimulator, controllers: Sequence[ControllerNode],
                   t: float) -> None:
        """
        Instant hook of an in-process lockstep run (see the class docstring).

        :param plant: the plant node; at t_k it still holds the commands of t_(k-1).
        :param controllers: the three controller nodes (their last results are of t_(k-1)).
        """
        if plant.instant > 0:
            row = self._open_row(plant.instant - 1)
            log = self._log
            log['state'][row] = plant.instant_state.to_array()
            log['measured'][row] = plant.instant_measured.to_array()
            log['commands'][row] = [getattr(plant.commands, COMMAND_FIELDS[axis])
                                    for axis in AXES]
            for controller in controllers:
                j = AXES.index(controller.axis)
                self._record_result(row, j, controller.last_result)
                sent, flown = log['setpoints'][row, j], controller.flown_setpoint
                if flown is not None and flown not in (sent, wrap_angle(sent)):
                    log['setpoints'][row, j] = flown  # one from another publisher
            self.complete = row + 1
            self.final_state = plant.plant.state.to_array()
        self.publish_setpoints(t)

    def _record_result(self, row: int, j: int, result: Optional[StepResult]) -> None:
        if result is None:
            return
        log = self._log
        log['status'][row, j] = result.status.value
        log['solve_time'][row, j] = result.solve_time
        log['active_constraints'][row, j] = result.active_constraints
        log['slack'][row, j] = result.slack

    def _open_row(self, row: int, t: Optional[float] = None) -> int:
        while row >= self._time.shape[0]:
            self._log = grown(self._log)
            self._answered = np.concatenate([self._answered, np.zeros_like(self._answered)])
            self._time = np.arange(2 * self._time.shape[0]) * self.control_period
        self._time[row] = row * self.control_period if t is None else t
        if self._first_row_wall is None:
            self._first_row_wall = time.monotonic()
        published = [getattr(self._published, name) for name in SETPOINT_NAMES]
        # In real time the controllers' periods are not the rows': a row that gets no step
        # result keeps what the controller flies, which may come from another publisher.
        self._log['setpoints'][row] = published if self.lockstep else \
            np.where(np.isfinite(self._flown), self._flown, published)
        self.rows = max(self.rows, row + 1)
        return row

    def _on_odom(self, message: Odometry) -> None:
        stamp = conversions.nanoseconds(message.header.stamp)
        if stamp == self._odom_stamp:
            return  # a repeat of a lockstep instant
        try:
            state = conversions.odometry_to_state(message)
        except ValueError:
            return
        self._odom_stamp = stamp
        if self._first_stamp is None:
            self._first_stamp = stamp
        if self.lockstep:
            # Row k is the instant of the stamp; a state of t_(k+1) means the plant had
            # every command of t_k, so rows 0 .. k are complete.
            row = self._open_row(round(stamp / NANOSECONDS / self.control_period))
            self.complete = row
            self.publish_setpoints(row * self.control_period)  # unless already sent
        else:
            elapsed = (stamp - self._first_stamp) / NANOSECONDS
            if elapsed < self.rows * self.control_period:
                return  # real time: one row per control period
            row = self._open_row(self.rows, elapsed)
            self._log['commands'][row] = self._log['commands'][row - 1] if row else math.nan
            self.complete = row
        self._log_measured(self._halves.add(Half.ODOMETRY, stamp, state))

    def _on_actuators(self, message: JointState) -> None:
        try:
            actuators = conversions.actuator_state(message)
        except ValueError:
            return
        stamp = conversions.nanoseconds(message.header.stamp)
        self._log_measured(self._halves.add(Half.ACTUATORS, stamp, actuators))

    def _log_measured(self, joined: Optional[Joined]) -> None:
        if joined is None:
            return
        row = round(joined.stamp / NANOSECONDS / self.control_period) if self.lockstep \
            else self.rows - 1
        if not 0 <= row < self.rows:
            return
        values = joined.state.to_array()
        self._log['measured'][row] = self._log['state'][row] = values
        self.final_state = values
        if not self.lockstep:  # real time: one state per row, the others are not logged
            self._halves.clear()

    def _on_command(self, j: int, message: Float64) -> None:
        if self.rows > 0:  # real time: the latest command of each axis
            self._log['commands'][self.rows - 1, j] = message.data

    def _on_step(self, j: int, message: Float64MultiArray) -> None:
        try:
            values = step_values(message)
            status = StepStatus(int(values['status']))
        except ValueError:
            return
        row = self.rows - 1
        if self.lockstep:  # the stamp is the instant's
            row = round(values['stamp'] / self.control_period)
        if not 0 <= row < self.rows:
            return
        result = StepResult(input=values['command'], status=status,
                            active_constraints=int(values['active_constraints']),
                            solve_time=values['solve_time'], slack=values['slack'])
        self._record_result(row, j, result)
        # The set point the controller flew with, also one from another publisher
        # (e.g. auv_mpc_setpoint), not just the one this mission sent.
        if math.isfinite(values['setpoint']):
            self._log['setpoints'][row, j] = self._flown[j] = values['setpoint']
        if self.lockstep:  # the command of the instant, exactly
            self._log['commands'][row, j] = result.input
            answered = self._answered[row]
            answered[j] = True
            if answered.all():  # the plant is about to start t_(k+1)
                self.publish_setpoints((row + 1) * self.control_period)

    def results_pending(self, rows: int) -> bool:
        """
        Tell whether step results of row ``rows - 1`` are still to come (lockstep, topics).

        A row is complete once the plant has had its commands; the results, on other
        topics from other processes, may come after.
        """
        row = rows - 1
        return (self._from_topics and self.lockstep and 0 <= row < self.rows
                and not self._answered[row].all())

    @property
    def odom_stamp(self) -> int:
        """Return the stamp (ns) of the newest odometry logged from the topic (-1: none)."""
        return self._odom_stamp

    def mark_end(self) -> None:
        """End the flight (the launcher stops spinning): :meth:`flown_wall_time` stops."""
        self._end_wall = time.monotonic()

    def flown_wall_time(self) -> float:
        """
        Return the wall seconds from the first row (0 before it) to :meth:`mark_end` (or now).

        The run without its start-up and without its shutdown (child processes ending).
        """
        if self._first_row_wall is None:
            return 0.0
        return (self._end_wall or time.monotonic()) - self._first_row_wall

    def latest(self) -> Optional[Tuple[float, np.ndarray, np.ndarray]]:
        """Return (time s, measured state, set points) of the newest row, None before the first."""
        if self.rows == 0:
            return None
        row = self.rows - 1
        return self._time[row], self._log['measured'][row], self._log['setpoints'][row]

    def trajectory(self, plant_name: str, plant_dt: float, wall_time: float,
                   rows: Optional[int] = None,
                   current: Optional[np.ndarray] = None) -> Trajectory:
        """
        Return the first ``rows`` complete rows (default all) as a Trajectory.

        :param current: the plant's NED current (m/s; default none), so that the speed
            axis is measured through the water as headless.
        """
        n = self.complete if rows is None else min(rows, self.complete)
        scenario = replace(self.scenario, duration=max(n, 1) * self.control_period)
        final = self._log['state'][n] if n < self.rows and self.lockstep else self.final_state
        return Trajectory(
            scenario=scenario, plant_name=plant_name, control_period=self.control_period,
            plant_dt=plant_dt, time=self._time[:n], final_state=final, wall_time=wall_time,
            current=current, **head(self._log, n))
