"""
The wheelbase delay: the front axle's two tracks under every axle behind it, later by x / v.

A vehicle driving at speed v over a road meets under an axle a distance d behind the front one
what its front wheels met d / v earlier. The tracks are piecewise linear between their samples
(the first-order hold the discretisation assumes), level (0) before the first sample and held
after the last, as sim_node's tracks are; each axle's inputs are those tracks at t - d / v,
their rates the slopes there (the given rates delayed, if the tracks come with them). On a
uniform grid a delay of a whole number of steps moves the samples themselves, bit for bit; any
other is interpolated.
"""

import numpy as np

from ..engine.clocked import track_on_grid
from ..physics.full_vehicle import input_names, LATERAL_ACCELERATION_INPUT
from ..physics.full_vehicle import LONGITUDINAL_ACCELERATION_INPUT
from ..physics.full_vehicle_parameters import FullVehicleParameters


def track_at(times_s, values, at_s, rates=None):
    """
    Return (value, rate) of a piecewise-linear track at `at_s`: 0 before it starts, held after.

    The node's track rule (`engine.clocked.track_on_grid`): the rate is the segment's slope (0
    from the last sample on), or `rates` (one per sample) interpolated as the values are.
    """
    values = np.asarray(values, float)
    if rates is None:
        value, slope = track_on_grid(at_s, times_s, values)
        return value[:, 0], slope[:, 0]
    value, _ = track_on_grid(at_s, times_s, np.column_stack([values, np.asarray(rates, float)]))
    return value[:, 0], value[:, 1]


def wheel_inputs(vehicle: FullVehicleParameters, time_s, left_m, right_m, speed_m_per_s,
                 lateral_acceleration_m_per_s2=0.0, longitudinal_acceleration_m_per_s2=0.0,
                 left_rate_m_per_s=None, right_rate_m_per_s=None) -> np.ndarray:
    """
    Return the full vehicle's input rows at `time_s` from the front axle's two tracks.

    Parameters
    ----------
    vehicle : FullVehicleParameters
        The vehicle; its axles' x give the delays.
    time_s : (n,) array
        The step grid, s, rising.
    left_m, right_m : (n,) arrays
        The road under the front left and right wheels at `time_s`, m (+ up).
    speed_m_per_s : float
        The vehicle's speed, m/s.
    lateral_acceleration_m_per_s2, longitudinal_acceleration_m_per_s2 : float or (n,) array
        The vehicle's accelerations, m/s^2.
    left_rate_m_per_s, right_rate_m_per_s : (n,) arrays, optional
        The tracks' rates; by default the slopes of the piecewise-linear tracks.

    Returns
    -------
    (n, n_inputs) array
        Rows in `physics.full_vehicle.input_names(vehicle)` order.

    """
    t = np.asarray(time_s, float)
    names = input_names(vehicle)
    u = np.zeros((len(t), len(names)))
    index = {name: i for i, name in enumerate(names)}
    steps = np.diff(t)
    uniform = len(t) > 1 and np.allclose(steps, steps[0], rtol=1e-9, atol=0.0)
    for axle, delay in zip(vehicle.axle_names, vehicle.axle_delays_s(speed_m_per_s)):
        whole = delay / steps[0] if uniform else 0.5
        shift = int(round(whole))
        for side, track, rates in (('left', left_m, left_rate_m_per_s),
                                   ('right', right_m, right_rate_m_per_s)):
            if abs(whole - shift) <= 1e-9:
                # A whole number of steps: the samples themselves, moved (the same bits).
                value, rate = (np.concatenate([np.zeros(min(shift, len(t))), w[:len(t) - shift]])
                               for w in track_at(t, track, t, rates))
            else:
                value, rate = track_at(t, track, t - delay, rates)
            u[:, index[f'road_{axle}_{side}_m']] = value
            u[:, index[f'road_rate_{axle}_{side}_m_per_s']] = rate
    u[:, index[LATERAL_ACCELERATION_INPUT]] = lateral_acceleration_m_per_s2
    u[:, index[LONGITUDINAL_ACCELERATION_INPUT]] = longitudinal_acceleration_m_per_s2
    return u
