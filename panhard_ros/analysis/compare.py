"""
The linear and the nonlinear vehicle on the same inputs: where they part.

`simulate_both` runs both models offline over a scenario's inputs; `figures` reduces one run's
time series (roll, tyre forces) to what the comparison tables show: peak roll, peak |LTR|, the
smallest tyre force (the linear model's goes negative where a wheel would lift), the time with a
wheel off the road and the number of lift-offs (`lift_offs`). The demo shows the same figures
from the replays of the two sim_nodes' recordings.
"""

from typing import Dict, NamedTuple

import numpy as np

from ..physics.nonlinear import NonlinearRollPlaneModel, run_record, small_motion_limit
from ..physics.parameters import VehicleParameters
from ..physics.roll_plane import full_inputs, load_transfer_ratio
from ..physics.stepping import simulate

SIGNALS = ('sprung_roll_rad', 'tyre_left', 'tyre_right')


class Figures(NamedTuple):
    """One model's run reduced to the comparison's figures."""

    peak_roll_deg: float
    peak_abs_ltr: float
    min_tyre_force_kn: float
    time_wheel_off_s: float    # a tyre force at or below zero
    lift_offs: int             # starts of such a stretch, both tyres


def figures(time_s, roll_rad, tyre_left_n, tyre_right_n) -> Figures:
    """Reduce a run's time series (uniformly sampled) to its Figures."""
    time_s = np.asarray(time_s, float)
    left, right = np.asarray(tyre_left_n, float), np.asarray(tyre_right_n, float)
    dt = float(np.median(np.diff(time_s))) if len(time_s) > 1 else 0.0
    off = np.column_stack([left <= 0.0, right <= 0.0])
    return Figures(float(np.degrees(np.abs(roll_rad).max())),
                   float(np.abs(load_transfer_ratio(left, right)).max()),
                   float(min(left.min(), right.min()) / 1e3),
                   float(np.count_nonzero(off.any(axis=1)) * dt), lift_offs(off))


def lift_offs(off, off_before=None) -> int:
    """
    Count the starts of a stretch off the road in `off` (steps x tyres, True: force <= 0).

    `off_before` is each tyre's state at the step before the first (None: on the road), so that
    a record taken in blocks counts as the whole would.
    """
    off = np.asarray(off, bool)
    before = np.zeros((1, off.shape[1]), bool) if off_before is None else np.reshape(
        np.asarray(off_before, bool), (1, off.shape[1]))
    return int(np.count_nonzero(np.diff(np.vstack([before, off]).astype(np.int8), axis=0) == 1))


def simulate_both(vehicle: VehicleParameters, grid, u, dt_s: float) -> Dict[str, dict]:
    """
    Run the linear 5-DOF model (with the overturning term) and the nonlinear model on inputs u.

    Both start at rest under u[0]. Returns {'linear': {...}, 'nonlinear': {...}}, each with the
    SIGNALS over the grid, its Figures and (nonlinear) the integrator's event counts.
    """
    out = {}
    u = full_inputs(u)
    linear = small_motion_limit(vehicle)
    y = linear.system.output(simulate(linear, u, dt_s), u, outputs=SIGNALS)
    out['linear'] = {name: y[:, i] for i, name in enumerate(SIGNALS)}
    nonlinear = NonlinearRollPlaneModel(vehicle)
    x, counts = run_record(nonlinear, u, dt_s)
    y = nonlinear.system.output(x, u, outputs=SIGNALS)
    out['nonlinear'] = {name: y[:, i] for i, name in enumerate(SIGNALS)}
    out['nonlinear']['counts'] = counts
    for run in out.values():
        run['figures'] = figures(grid, run['sprung_roll_rad'], run['tyre_left'],
                                 run['tyre_right'])
    return out


TABLE_ROWS = (('peak roll (deg)', 'peak_roll_deg', '.3f'), ('peak |LTR|', 'peak_abs_ltr', '.3f'),
              ('smallest tyre force (kN)', 'min_tyre_force_kn', '.1f'),
              ('time with a wheel off the road (s)', 'time_wheel_off_s', '.3f'),
              ('lift-offs', 'lift_offs', 'd'))


def table(linear: Figures, nonlinear: Figures) -> str:
    """Return the two runs' figures side by side as a Markdown table."""
    lines = ['| figure | linear | nonlinear |', '| --- | --- | --- |']
    for title, key, spec in TABLE_ROWS:
        lines.append(f'| {title} | {format(getattr(linear, key), spec)} | '
                     f'{format(getattr(nonlinear, key), spec)} |')
    return '\n'.join(lines)
