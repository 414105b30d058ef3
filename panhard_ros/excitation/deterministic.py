"""
Deterministic excitations: manoeuvres, harmonic roads, potholes and user CSV records.

Every function takes sample times t (s) and returns SI values: lateral acceleration in m/s^2
(REP 103, + to the left), road elevation in m (up) with its rate in m/s, for the left and right
tracks. `model_inputs` assembles them into the model's input matrix.

- Lane change (Yin 1997, section 3.3.1): a_y = a_0 sin(2 pi f t), 0.3 g at about 0.3 Hz.
- Steady turn: a ramp to a level, then held.
- Harmonic road (section 3.3.2): in phase f_L = f_R, out of phase f_L = -f_R.
- Potholes (seeds 001 and 002): half-sine dips of a depth, lasting length / speed, under the left,
  right or both tracks (e.g. 25 mm deep, 200 mm long, at 60 km/h).
"""

import csv
import math
from pathlib import Path

import numpy as np

from ..physics.roll_plane import N_INPUTS

CSV_COLUMNS = ('time_s', 'left_m', 'right_m')
CSV_OPTIONAL = 'lateral_acceleration_m_per_s2'


def harmonic_lateral(t, amplitude_m_per_s2, frequency_hz, phase_rad=0.0):
    """Lane change: a_0 sin(2 pi f t + phase)."""
    return amplitude_m_per_s2 * np.sin(2 * np.pi * frequency_hz * np.asarray(t, float) + phase_rad)


def steady_turn(t, level_m_per_s2, ramp_s, start_s=0.0):
    """Lateral acceleration ramping linearly from 0 at start_s to level over ramp_s, then held."""
    if not ramp_s > 0:
        raise ValueError(f'ramp_s = {ramp_s!r}: must be > 0')
    return level_m_per_s2 * np.clip((np.asarray(t, float) - start_s) / ramp_s, 0.0, 1.0)


def harmonic_road(t, amplitude_m, frequency_hz, kind='out_of_phase'):
    """(left, right, left_rate, right_rate) of a harmonic road, in or out of phase."""
    signs = {'in_phase': 1.0, 'out_of_phase': -1.0}
    if kind not in signs:
        raise ValueError(f'kind = {kind!r}: must be one of {", ".join(signs)}')
    w = 2 * np.pi * frequency_hz
    t = np.asarray(t, float)
    left, rate = amplitude_m * np.sin(w * t), amplitude_m * w * np.cos(w * t)
    return left, signs[kind] * left, rate, signs[kind] * rate


def pothole(t, depth_m, length_m, speed_m_per_s, start_s=0.0, side='both'):
    """(left, right, left_rate, right_rate) of a half-sine dip lasting length / speed."""
    for name, value in (('depth_m', depth_m), ('length_m', length_m),
                        ('speed_m_per_s', speed_m_per_s)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f'{name} = {value!r}: must be positive and finite')
    if side not in ('left', 'right', 'both'):
        raise ValueError(f"side = {side!r}: must be 'left', 'right' or 'both'")
    duration = length_m / speed_m_per_s
    tau = (np.asarray(t, float) - start_s) / duration
    inside = (tau >= 0) & (tau <= 1)
    dip = np.where(inside, -depth_m * np.sin(np.pi * tau), 0.0)
    rate = np.where(inside, -depth_m * np.pi / duration * np.cos(np.pi * tau), 0.0)
    zero = np.zeros_like(dip)
    left = (dip, rate) if side in ('left', 'both') else (zero, zero)
    right = (dip, rate) if side in ('right', 'both') else (zero, zero)
    return left[0], right[0], left[1], right[1]


def model_inputs(n, road=None, lateral_m_per_s2=None):
    """Input matrix (n, 5) from a road tuple (left, right, left_rate, right_rate) and a_y."""
    u = np.zeros((n, N_INPUTS))
    if road is not None:
        for col, values in enumerate(road):
            u[:, col] = values
    if lateral_m_per_s2 is not None:
        u[:, 4] = lateral_m_per_s2
    return u


def load_csv(path):
    """
    Read a user's record: columns time_s, left_m, right_m and optionally the lateral acceleration.

    Returns (t, left, right, lateral or None). Refuses, naming the row and column: a missing
    column, a value that is not a finite number, times that do not increase.
    """
    path = Path(path)
    with open(path, newline='') as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        missing = [c for c in CSV_COLUMNS if c not in header]
        if missing:
            raise ValueError(f'{path}: missing column(s) {", ".join(missing)}; header is '
                             f'{", ".join(header) or "empty"}; expected {", ".join(CSV_COLUMNS)}'
                             f' [, {CSV_OPTIONAL}]')
        columns = list(CSV_COLUMNS) + ([CSV_OPTIONAL] if CSV_OPTIONAL in header else [])
        rows = []
        for line, row in enumerate(reader, start=2):
            values = []
            for c in columns:
                try:
                    v = float(row[c])
                except (TypeError, ValueError):
                    raise ValueError(f'{path}:{line}: {c} = {row[c]!r} is not a number') from None
                if not math.isfinite(v):
                    raise ValueError(f'{path}:{line}: {c} = {row[c]!r} is not finite')
                values.append(v)
            if rows and values[0] <= rows[-1][0]:
                raise ValueError(f'{path}:{line}: time_s = {values[0]} does not increase '
                                 f'(previous {rows[-1][0]})')
            rows.append(values)
    if len(rows) < 2:
        raise ValueError(f'{path}: needs at least two rows, has {len(rows)}')
    data = np.array(rows)
    lateral = data[:, 3] if data.shape[1] > 3 else None
    return data[:, 0], data[:, 1], data[:, 2], lateral
