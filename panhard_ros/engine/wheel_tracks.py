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
"""

import numpy as np

from .clocked import ClockedSimulation, SampleTrack, track_on_grid
from ..physics.full_vehicle_parameters import FullVehicleParameters
from ..physics.stepping import Stepper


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
        and each axle behind meets it its wheelbase over this speed later.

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
        self.longitudinal = SampleTrack(1)

    @property
    def road_memory_s(self) -> float:
        """Return how far back the road's samples are still needed, s (the rearmost delay)."""
        return self.delays_s[-1] if self.delays_s else 0.0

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
        for delay in self.delays_s:
            for row, (road, slope) in enumerate(self.road.along([t - delay for t in times_s])):
                heights[row] += road[:2]
                rates[row] += road[2:4] if road[4] == 1.0 else slope[:2]
        return [tuple(h) + tuple(r) + (a_y, a_x)
                for h, r, a_y, a_x in zip(heights, rates, lateral, longitudinal)]

    def forget_used(self) -> None:
        """Drop the samples no step needs any more (the road's: behind the rearmost axle)."""
        time_s = self.time_s
        self.road.forget_before(time_s - self.road_memory_s)
        self.lateral.forget_before(time_s)
        self.longitudinal.forget_before(time_s)


def wheel_inputs_on_grid(grid, vehicle: FullVehicleParameters, speed_m_per_s, road, lateral,
                         longitudinal) -> np.ndarray:
    """
    Return a full vehicle's input rows at many times, as `WheelTracksSimulation` makes them.

    `road`, `lateral` and `longitudinal` are each (times, values) of a track's samples, in the
    simulation's track layout; `speed_m_per_s` None: the road under every wheel, else the
    front's with each axle's delay. The same rules as `_input_rows` (`track_on_grid`'s).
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
        for axle, delay in enumerate(vehicle.axle_delays_s(speed_m_per_s)):
            value, slope = on_grid(*road, grid - delay)
            u[:, 2 * axle:2 * axle + 2] = value[:, :2]
            u[:, n + 2 * axle:n + 2 * axle + 2] = np.where(value[:, 4:5] == 1.0, value[:, 2:4],
                                                           slope[:, :2])
    u[:, 2 * n] = on_grid(*lateral, grid)[0][:, 0]
    u[:, 2 * n + 1] = on_grid(*longitudinal, grid)[0][:, 0]
    return u
