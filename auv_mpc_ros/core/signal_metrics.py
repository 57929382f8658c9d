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
Measures of sampled signals: step response, error integral, command activity, hold.

Pure functions of arrays (time s, outputs and commands in their own units), the
pieces :mod:`auv_mpc_ros.core.metrics` makes its per-axis figures of.
"""

import math
from typing import Optional, Tuple

import numpy as np

#: Band within which the output has reached its set point, for the hold excursion:
#: this fraction of the step, or this many output units (m/s, rad, m) at least.
HOLD_BAND = 0.02


def _first_crossing(time: np.ndarray, progress: np.ndarray, level: float) -> Optional[float]:
    """First time (interpolated) at which ``progress`` reaches ``level``; None if never."""
    above = np.flatnonzero(progress >= level)
    if above.size == 0:
        return None
    i = above[0]
    if i == 0:
        return float(time[0])
    p0, p1 = progress[i - 1], progress[i]
    return float(time[i - 1] + (level - p0) / (p1 - p0) * (time[i] - time[i - 1]))


def rise_time(time: np.ndarray, output: np.ndarray, initial: float, final: float,
              low: float = 0.1, high: float = 0.9) -> Optional[float]:
    """
    Time (s) the output takes from ``low`` to ``high`` of the way from ``initial`` to ``final``.

    None if the output never reaches ``high`` (or ``initial == final``).
    """
    span = final - initial
    if span == 0.0:
        return None
    progress = (np.asarray(output, dtype=float) - initial) / span
    time = np.asarray(time, dtype=float)
    t_low = _first_crossing(time, progress, low)
    t_high = _first_crossing(time, progress, high)
    if t_low is None or t_high is None:
        return None
    return t_high - t_low


def settling_time(time: np.ndarray, error: np.ndarray, band: float) -> Optional[float]:
    """
    Time (s) after ``time[0]`` from which |error| stays <= ``band``.

    The exit from the band is interpolated between the last sample outside
    and the next one.  None if the last sample is outside the band.
    """
    time = np.asarray(time, dtype=float)
    magnitude = np.abs(np.asarray(error, dtype=float))
    outside = np.flatnonzero(magnitude > band)
    if outside.size == 0:
        return 0.0
    i = outside[-1]
    if i == magnitude.size - 1:
        return None
    e0, e1 = magnitude[i], magnitude[i + 1]
    crossing = time[i] + (e0 - band) / (e0 - e1) * (time[i + 1] - time[i])
    return float(crossing - time[0])


def overshoot(output: np.ndarray, initial: float, final: float) -> float:
    """Largest excursion (output units, >= 0) beyond ``final`` in the direction of the step."""
    direction = math.copysign(1.0, final - initial)
    return max(0.0, float(np.max((np.asarray(output, dtype=float) - final) * direction)))


def integral_absolute_error(time: np.ndarray, error: np.ndarray) -> float:
    """Integral of |error| over ``time`` (trapezoid rule; error units x s)."""
    return float(np.trapezoid(np.abs(np.asarray(error, dtype=float)),
                              np.asarray(time, dtype=float)))


def total_variation(signal: np.ndarray) -> float:
    """Control effort sum |u[k] - u[k-1]| (units of u)."""
    return float(np.sum(np.abs(np.diff(np.asarray(signal, dtype=float)))))


def reversals(command: np.ndarray, dead_band: float) -> int:
    """
    Count the reversals of ``command``: turning points with a swing above ``dead_band``.

    The command's direction of motion changes when it moves back from its last
    extreme by more than ``dead_band`` (input units); jitter within the band is no
    reversal (a servo's backlash hides it), however many samples it lasts.
    """
    values = np.asarray(command, dtype=float)
    if values.size == 0:
        return 0
    count, direction, extreme = 0, 0.0, float(values[0])
    for value in values[1:].tolist():
        if direction == 0.0:
            if abs(value - extreme) > dead_band:
                direction, extreme = math.copysign(1.0, value - extreme), value
        elif (value - extreme) * direction > 0.0:
            extreme = value
        elif (extreme - value) * direction > dead_band:
            count, direction, extreme = count + 1, -direction, value
    return count


def manoeuvre_reversals(time: np.ndarray, command: np.ndarray, setpoint: np.ndarray,
                        output: np.ndarray, dead_band: float) -> Tuple[int, int]:
    """
    Reversals of ``command`` in the two manoeuvres of a step: its start and its arrival.

    The start (a dive's pitch-over) runs from the first sample for 30 s, or until
    the arrival if sooner; the arrival (the level-off) from 5 s before the output
    first comes within 10 % of the step (2 output units at least) to 40 s after.

    :param time: sample times (s); the step is at time[0].
    :param command: the fin command (rad) per sample.
    :param setpoint: set point per sample (its last value is the target).
    :param output: controlled output per sample.
    :param dead_band: swing below which a turning point is no reversal (input units).
    :return: (reversals at the start, reversals at the arrival).
    """
    time, command = np.asarray(time, dtype=float), np.asarray(command, dtype=float)
    output = np.asarray(output, dtype=float)
    error = np.abs(np.asarray(setpoint, dtype=float) - output)
    step = abs(float(setpoint[-1]) - float(output[0]))
    near = np.flatnonzero(error < max(2.0, 0.1 * step))
    arrival = time[near[0]] if near.size else time[-1]
    start = command[time < min(time[0] + 30.0, arrival)]
    end = command[(time >= arrival - 5.0) & (time < arrival + 40.0)]
    return reversals(start, dead_band), reversals(end, dead_band)


def hold_excursion(setpoint: np.ndarray, error: np.ndarray, band: float) -> float:
    """
    Largest |error| once the output is within the band, per constant set-point segment.

    :param setpoint: set point per sample; a segment is a run of equal values.
    :param error: set point minus output per sample (wrapped for angles).
    :param band: absolute band (output units) for a segment that starts on target;
        a segment after a step of size D uses ``band`` or 2 % of |D|, the larger.
    """
    setpoint = np.asarray(setpoint, dtype=float)
    magnitude = np.abs(np.asarray(error, dtype=float))
    starts = np.concatenate([[0], np.flatnonzero(np.diff(setpoint) != 0.0) + 1, [setpoint.size]])
    worst = 0.0
    for begin, end in zip(starts[:-1], starts[1:]):
        step = abs(setpoint[begin] - setpoint[begin - 1]) if begin > 0 else 0.0
        inside = np.flatnonzero(magnitude[begin:end] <= max(band, HOLD_BAND * step))
        if inside.size:
            worst = max(worst, float(magnitude[begin + inside[0]:end].max()))
    return worst
