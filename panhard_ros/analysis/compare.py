"""
The linear and the nonlinear vehicle on the same inputs: where they part.

`simulate_both` runs both models offline over a scenario's inputs and reduces each run to what
the comparison tables show (`Figures`, read from the one metric set, `analysis.metrics`): peak
roll, peak |LTR|, the smallest tyre force (the linear model's goes negative where a wheel would
lift), the time with a wheel off the road and the lift-offs (the nonlinear integrator's located
count). The demo shows the same figures from the replays of the two sim_nodes' recordings.
"""

from typing import Dict, NamedTuple

from .metrics import lift_off_count, OUTPUTS, RunMetrics
from ..physics.nonlinear import NonlinearRollPlaneModel, run_record, small_motion_limit
from ..physics.parameters import VehicleParameters
from ..physics.roll_plane import full_inputs
from ..physics.stepping import simulate

SIGNALS = ('sprung_roll_rad', 'tyre_left', 'tyre_right')


class Figures(NamedTuple):
    """One model's run reduced to the comparison's figures."""

    peak_roll_deg: float
    peak_abs_ltr: float
    min_tyre_force_kn: float
    time_wheel_off_s: float    # a tyre off the road (analysis.metrics.off_road)
    lift_offs: int             # both tyres

    @classmethod
    def from_metrics(cls, figures: dict, events=None) -> 'Figures':
        """
        Take them from a run's metric figures (`RunMetrics.figures`, a replay's summary).

        The lift-offs by `analysis.metrics.lift_off_count` (the integrator's `events`).
        """
        return cls(figures['sprung_roll_peak_deg'], figures['peak_abs_load_transfer_ratio'],
                   figures['min_tyre_force_n'] / 1e3, figures['time_with_tyre_lift_off_s'],
                   lift_off_count(figures, events))


def simulate_both(vehicle: VehicleParameters, grid, u, dt_s: float) -> Dict[str, dict]:
    """
    Run the linear 5-DOF model (with the overturning term) and the nonlinear model on inputs u.

    Both start at rest under u[0]. Returns {'linear': {...}, 'nonlinear': {...}}, each with the
    SIGNALS over the grid, its Figures and (nonlinear) the integrator's event counts.
    """
    u = full_inputs(u)
    linear = small_motion_limit(vehicle)
    out = {'linear': _reduced(linear.system, simulate(linear, u, dt_s), u, dt_s, None)}
    nonlinear = NonlinearRollPlaneModel(vehicle)
    x, counts = run_record(nonlinear, u, dt_s)
    out['nonlinear'] = _reduced(nonlinear.system, x, u, dt_s, counts)
    out['nonlinear']['counts'] = counts
    return out


def _reduced(system, x, u, dt_s, events):
    y = system.output(x, u, outputs=OUTPUTS)
    metrics = RunMetrics(dt_s)
    metrics.add(y)
    run = {name: y[:, OUTPUTS.index(name)] for name in SIGNALS}
    run['figures'] = Figures.from_metrics(metrics.figures(), events)
    return run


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
