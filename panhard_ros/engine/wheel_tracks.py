"""
A full vehicle's fixed-step integration up to a clock: the road under every wheel, or the front.

`WheelTracksSimulation` is `clocked.ClockedSimulation` (the same grid, the same steps to a
clock, overruns and jumps) for a `physics.full_vehicle.FullVehicleModel`, with its own tracks:

- the road, either under every wheel (a track row: each wheel's elevation, then each wheel's
  rate, then 1.0 where the sample gave rates, in `FullVehicleParameters.wheel_names` order), or
  under the front axle's two wheels only (a row as the roll plane's: left, right, their rates,
  rates given), each axle behind taking them its wheelbase over the speed later
  (`FullVehicleParameters.axle_delays_s`, on the track's own interpolant);
- the lateral and the longitudinal acceleration (one value each).

Each step's input row is the model's (`physics.full_vehicle.input_names`): a track's value at
the step's end, its rates where both bracketing samples gave them and its slope elsewhere, as
the roll plane's tracks do. Samples stay as long as the rearmost axle still needs them.

With the road under the front wheels, the speed may change (`road_speed` samples, a
`DistanceTrack`): each axle then meets the road where the front met it when the vehicle had
travelled its wheelbase less, the distance the integral of the speed's interpolant.
"""

from bisect import bisect_right
from collections import deque
import math

import numpy as np

from .clocked import ClockedSimulation, SampleTrack, track_on_grid
from ..physics.full_vehicle_parameters import FullVehicleParameters
from ..physics.stepping import Stepper


class DistanceTrack(SampleTrack):
    """
    The vehicle's speed samples (m/s, >= 0) and the distance it has travelled between them.

    The speed is the samples' linear interpolant, the last one held, `speed_m_per_s` (the
    parameter's) before the first; the distance its integral from the first sample on (0 there).
    `distance_at` and its inverse `time_at` are exact on that interpolant (a quadratic within a
    segment), in plain float arithmetic.
    """

    def __init__(self, speed_m_per_s: float):
        super().__init__(1)
        self.speed_before_m_per_s = float(speed_m_per_s)
        self._distances = deque()   # the distance at each kept sample, m
        self._first_kept = True     # no sample forgotten yet: before the first, the parameter

    def extend(self, times_s, values) -> None:
        """Append speed samples (see `SampleTrack.extend`) and the distance at each."""
        if not len(times_s):
            return
        kept = len(self._times)
        replaces = kept and float(np.asarray(times_s, float).reshape(-1)[0]) == self._times[-1]
        super().extend(times_s, values)
        times, speeds, distances = self._times, self._values, self._distances
        first = kept - 1 if replaces else kept   # the first sample whose distance is new
        while len(distances) > first:
            distances.pop()
        for i in range(first, len(times)):
            if i == 0:
                distances.append(0.0)
            else:
                span = times[i] - times[i - 1]
                distances.append(distances[i - 1]
                                 + 0.5 * (speeds[i - 1][0] + speeds[i][0]) * span)

    def forget_before(self, time_s: float) -> None:
        """Drop what no time at or after `time_s` needs (the distances with their samples)."""
        before = len(self._times)
        super().forget_before(time_s)
        for _ in range(before - len(self._times)):
            self._distances.popleft()
            self._first_kept = False

    def clear(self):
        """Forget all samples."""
        super().clear()
        self._distances.clear()

    def distance_at(self, time_s: float) -> float:
        """Return the distance travelled at `time_s` (m; 0 at the first sample)."""
        times, speeds, distances = self._times, self._values, self._distances
        if time_s <= times[0]:
            speed = self.speed_before_m_per_s if self._first_kept else speeds[0][0]
            return distances[0] + speed * (time_s - times[0])
        i = bisect_right(times, time_s) - 1
        if i == len(times) - 1:
            return distances[i] + speeds[i][0] * (time_s - times[i])
        v0, v1 = speeds[i][0], speeds[i + 1][0]
        x = time_s - times[i]
        return distances[i] + v0 * x + 0.5 * (v1 - v0) / (times[i + 1] - times[i]) * x * x

    def time_at(self, distance_m: float) -> float:
        """Return the first time the distance travelled reaches `distance_m`."""
        times, speeds, distances = self._times, self._values, self._distances
        if distance_m <= distances[0]:
            speed = self.speed_before_m_per_s if self._first_kept else speeds[0][0]
            return times[0] + (distance_m - distances[0]) / speed if speed > 0 else times[0]
        i = bisect_right(distances, distance_m) - 1
        while i > 0 and distances[i - 1] == distances[i]:
            i -= 1   # a stop: the first time it got there
        gap = distance_m - distances[i]
        v0 = speeds[i][0]
        if i == len(times) - 1:
            return times[i] + gap / v0 if v0 > 0 else times[i]
        span = times[i + 1] - times[i]
        a = (speeds[i + 1][0] - v0) / span
        # a/2 x^2 + v0 x = gap, the root in [0, span] (written not to cancel).
        root = math.sqrt(max(v0 * v0 + 2.0 * a * gap, 0.0))
        return times[i] + (2.0 * gap / (v0 + root) if v0 + root > 0 else 0.0)


class WheelTracksSimulation(ClockedSimulation):
    """
    A full vehicle's Stepper driven by a clock and its road and acceleration tracks.

    Parameters
    ----------
    stepper : Stepper
        The full vehicle's (its inputs `physics.full_vehicle.input_names(vehicle)`).
    start_time_s : float
        The grid's origin, s.
    vehicle : FullVehicleParameters
        Its wheels name the road track's columns; its axles' places give the delays.
    max_substeps : int, optional
        The most steps one `advance_to` takes (beyond, it jumps and counts an overrun).
    speed_m_per_s : float, optional
        None: the road comes under every wheel. A speed: it comes under the front wheels only,
        and each axle behind meets it its wheelbase over this speed later; once `speed` (a
        DistanceTrack of this speed) has samples, its wheelbase less of distance later.

    """

    def __init__(self, stepper: Stepper, start_time_s: float, vehicle: FullVehicleParameters,
                 max_substeps: int = 200, speed_m_per_s=None):
        super().__init__(stepper, start_time_s, max_substeps, actuation=None)
        self.vehicle = vehicle
        self.wheels = len(vehicle.wheel_names)
        self.speed_m_per_s = speed_m_per_s
        if speed_m_per_s is None:
            self.road = SampleTrack(2 * self.wheels + 1)
            self.delays_s = None
        else:
            self.road = SampleTrack(5)
            self.delays_s = vehicle.axle_delays_s(speed_m_per_s)
        self.speed = DistanceTrack(speed_m_per_s or 0.0)
        self.longitudinal = SampleTrack(1)
        front = vehicle.axles[0].x_m
        self.gaps_m = tuple(front - a.x_m for a in vehicle.axles)   # behind the front axle

    @property
    def road_memory_s(self) -> float:
        """Return how far back the road's samples are still needed, s (the rearmost delay)."""
        if self.delays_s and len(self.speed):
            return self.time_s - self._meeting_times(self.gaps_m[-1], [self.time_s])[0]
        return self.delays_s[-1] if self.delays_s else 0.0

    def _meeting_times(self, gap_m, times_s):
        """Return when the front axle was where an axle `gap_m` behind it is at `times_s`."""
        if not len(self.speed):
            delay = gap_m / self.speed_m_per_s if gap_m else 0.0
            return [t - delay for t in times_s]
        speed = self.speed
        return [speed.time_at(speed.distance_at(t) - gap_m) if gap_m else t for t in times_s]

    def inputs_at(self, time_s: float) -> np.ndarray:
        """Return the model's input vector at a time, from the tracks."""
        return np.array(self._input_rows((time_s,))[0])

    def _input_rows(self, times_s, starts_s=None):
        """Return the model's input rows at ascending times (`starts_s`: no actuators here)."""
        lateral = [value[0] for value, _ in self.lateral.along(times_s)]
        longitudinal = [value[0] for value, _ in self.longitudinal.along(times_s)]
        n = self.wheels
        if self.delays_s is None:
            rows = []
            for (road, slope), a_y, a_x in zip(self.road.along(times_s), lateral, longitudinal):
                rates = road[n:2 * n] if road[2 * n] == 1.0 else slope[:n]
                rows.append(road[:n] + tuple(rates) + (a_y, a_x))
            return rows
        heights = [[] for _ in times_s]
        rates = [[] for _ in times_s]
        varying = len(self.speed) > 0
        for delay, gap in zip(self.delays_s, self.gaps_m):
            met = (self._meeting_times(gap, times_s) if varying
                   else [t - delay for t in times_s])
            for row, (road, slope) in enumerate(self.road.along(met)):
                heights[row] += road[:2]
                rates[row] += road[2:4] if road[4] == 1.0 else slope[:2]
        return [tuple(h) + tuple(r) + (a_y, a_x)
                for h, r, a_y, a_x in zip(heights, rates, lateral, longitudinal)]

    def forget_used(self) -> None:
        """Drop the samples no step needs any more (the road's: behind the rearmost axle)."""
        time_s = self.time_s
        memory = self.road_memory_s
        self.road.forget_before(time_s - memory)
        self.speed.forget_before(time_s - memory)
        self.lateral.forget_before(time_s)
        self.longitudinal.forget_before(time_s)


def wheel_inputs_on_grid(grid, vehicle: FullVehicleParameters, speed_m_per_s, road, lateral,
                         longitudinal, speed=None) -> np.ndarray:
    """
    Return a full vehicle's input rows at many times, as `WheelTracksSimulation` makes them.

    `road`, `lateral` and `longitudinal` are each (times, values) of a track's samples, in the
    simulation's track layout; `speed_m_per_s` None: the road under every wheel, else the
    front's with each axle's delay, or with `speed` samples (times, values) its distance's
    (`DistanceTrack`). The same rules as `_input_rows` (`track_on_grid`'s).
    """
    grid = np.asarray(grid, float)
    n = len(vehicle.wheel_names)
    u = np.zeros((len(grid), 2 * n + 2))

    def on_grid(times, values, at):
        if not len(times):
            width = np.shape(values)[1] if np.ndim(values) == 2 else 1
            return np.zeros((len(at), width)), np.zeros((len(at), width))
        return track_on_grid(at, times, values)

    if speed_m_per_s is None:
        value, slope = on_grid(*road, grid)
        u[:, :n] = value[:, :n]
        u[:, n:2 * n] = np.where(value[:, 2 * n:2 * n + 1] == 1.0, value[:, n:2 * n],
                                 slope[:, :n])
    else:
        distance = None
        if speed is not None and len(speed[0]):
            distance = DistanceTrack(speed_m_per_s)
            distance.extend(*speed)
        front = vehicle.axles[0].x_m
        for axle, delay in enumerate(vehicle.axle_delays_s(speed_m_per_s)):
            gap = front - vehicle.axles[axle].x_m
            if distance is None or not gap:
                met = grid - delay
            else:
                met = np.array([distance.time_at(distance.distance_at(t) - gap)
                                for t in grid.tolist()])
            value, slope = on_grid(*road, met)
            u[:, 2 * axle:2 * axle + 2] = value[:, :2]
            u[:, n + 2 * axle:n + 2 * axle + 2] = np.where(value[:, 4:5] == 1.0, value[:, 2:4],
                                                           slope[:, :2])
    u[:, 2 * n] = on_grid(*lateral, grid)[0][:, 0]
    u[:, 2 * n + 1] = on_grid(*longitudinal, grid)[0][:, 0]
    return u


def road_memory_s(vehicle: FullVehicleParameters, speed_m_per_s: float, speed, time_s: float):
    """
    Return how far back from `time_s` the rear axle meets the front's road, s.

    At the constant `speed_m_per_s`, or with `speed` samples (times, values) their distance's.
    """
    gap = vehicle.axles[0].x_m - vehicle.axles[-1].x_m
    if speed is None or not len(speed[0]):
        return gap / speed_m_per_s
    distance = DistanceTrack(speed_m_per_s)
    distance.extend(*speed)
    return time_s - distance.time_at(distance.distance_at(time_s) - gap)
