"""
The seeds' pothole excitations of a full vehicle: which wheels, how deep, how long.

Seeds 001 and 002 excite their truck by a time-bounded sine under some of its wheels at once
(seed 002, its Table 2 of forcing functions): excitation I every wheel, III the rear axle's
wheels, V the front left and the back left wheel. Here III is every wheel behind the front axle
(both axles of the tandem) and V the front left wheel with the left wheels behind it. Each case
is a depth at a speed over the seeds' time window; the printed functions, e.g.
If(and(time > 11.3 s, time < 12.1 s), 25 Sin(2.4 time), 0), take the sine of absolute time, so
as printed they jump at both ends of the window and rise above the road first (25 Sin(2.4 x
11.3 s) = 22.9 mm). The seeds describe "the first half trough of the sine function" over the
window with peak-to-trough amplitudes of 25 and 50 mm: that is what is built here, a half-sine
trough of the case's depth over its window, the road level outside it.
"""

from typing import NamedTuple

import numpy as np

from ..physics.full_vehicle import input_names
from ..physics.full_vehicle_parameters import FullVehicleParameters

PATTERNS = ('I', 'III', 'V')


class SeedPothole(NamedTuple):
    """One of the seeds' pothole cases: its depth, the vehicle's speed and the time window."""

    depth_m: float
    speed_km_per_h: float
    start_s: float
    end_s: float


# Seed 002, Table 2 (the forcing functions w_25,60, w_25,80, O_50,60).
SEED_POTHOLES = {
    'w25_60': SeedPothole(0.025, 60.0, 11.3, 12.1),
    'w25_80': SeedPothole(0.025, 80.0, 11.0, 11.6),
    'w50_60': SeedPothole(0.050, 60.0, 12.7, 14.0),
}


def pattern_wheels(vehicle, pattern: str) -> tuple:
    """
    Return the wheels (`front_left`, ...) a seeds' excitation pattern (I, III, V) moves.

    `vehicle` is a FullVehicleParameters or its axles' names, front to back.
    """
    if pattern not in PATTERNS:
        raise ValueError(f'pattern = {pattern!r}: must be one of {", ".join(PATTERNS)}')
    axles = tuple(getattr(vehicle, 'axle_names', vehicle))
    front, behind = axles[0], axles[1:]
    if pattern == 'I':
        return tuple(f'{a}_{side}' for a in axles for side in ('left', 'right'))
    if not behind:
        raise ValueError(f'pattern {pattern}: a one-axle vehicle has no wheels behind its front')
    if pattern == 'III':
        return tuple(f'{a}_{side}' for a in behind for side in ('left', 'right'))
    return (f'{front}_left',) + tuple(f'{a}_left' for a in behind)


def half_sine_trough(time_s, start_s, end_s, depth_m):
    """Return (height, rate) of a half-sine trough of `depth_m` from start_s to end_s, else 0."""
    t = np.asarray(time_s, float)
    length = end_s - start_s
    inside = (t > start_s) & (t < end_s)
    phase = np.pi * (t - start_s) / length
    height = np.where(inside, -depth_m * np.sin(phase), 0.0)
    rate = np.where(inside, -depth_m * np.pi / length * np.cos(phase), 0.0)
    return height, rate


def seed_pothole_inputs(vehicle: FullVehicleParameters, pattern: str, case: str,
                        time_s) -> np.ndarray:
    """
    Return the full vehicle's input rows for a seeds' case under a pattern's wheels at once.

    Parameters
    ----------
    vehicle : FullVehicleParameters
        The vehicle (its wheels name the inputs).
    pattern : {'I', 'III', 'V'}
        Which wheels meet the pothole (`pattern_wheels`).
    case : {'w25_60', 'w25_80', 'w50_60'}
        Depth and speed, with the seeds' time window (`SEED_POTHOLES`).
    time_s : (n,) array
        The step grid, s.

    Returns
    -------
    (n, n_inputs) array
        Rows in `physics.full_vehicle.input_names(vehicle)` order; no accelerations.

    """
    if case not in SEED_POTHOLES:
        raise ValueError(f'case = {case!r}: must be one of {", ".join(SEED_POTHOLES)}')
    pothole = SEED_POTHOLES[case]
    names = input_names(vehicle)
    u = np.zeros((len(np.asarray(time_s)), len(names)))
    height, rate = half_sine_trough(time_s, pothole.start_s, pothole.end_s, pothole.depth_m)
    for wheel in pattern_wheels(vehicle, pattern):
        u[:, names.index(f'road_{wheel}_m')] = height
        u[:, names.index(f'road_rate_{wheel}_m_per_s')] = rate
    return u
