"""
Print doc/nonlinear.md's tables: the look-ahead's predicted wheel lift against when it happened.

Lane changes, a sin(2 pi f t) from rest (the thesis's shape), at an amplitude that lifts a wheel:
the linear heavy truck (roll plane; its tyre load reaches zero), the nonlinear heavy truck and
the nonlinear full vehicle (the seeds' truck with load B; a tyre leaves the road). The
look-ahead from every 10 ms tick (points every 50 ms; the nonlinear models run ahead at 10 ms),
the inputs extrapolated (the lateral acceleration at its slope over the tick before) or held,
over several horizons:

    PYTHONPATH=. .venv/bin/python doc/look_ahead_table.py
"""

import numpy as np
import panhard_ros
from panhard_ros.analysis.metrics import off_road
from panhard_ros.analysis.rollover_preview import (
    NonlinearRolloverPreview, predictions_along, RolloverPreview,
)
from panhard_ros.excitation.scenarios import ScenarioSettings

HORIZONS_S = (0.25, 0.5, 1.0, 2.0)
LEADS_S = (1.0, 0.5, 0.25, 0.1)
POINT_S = 0.05
EVERY = 10
CASES = (('heavy_truck', 'linear', 7.5, 0.2, 3.0), ('heavy_truck', 'nonlinear', 7.5, 0.2, 3.0),
         ('three_axle_truck_load_b', 'nonlinear', 5.0, 0.15, 4.0))


def lift_time(run):
    """Return (s, wheel): the first wheel's lift (a linear tyre's force crossing zero)."""
    model = run.model
    if model.nonlinear:
        names = [n for n in model.names if n.endswith('_in_contact')]
        contact = np.column_stack([run[n] for n in names])
        k = int(np.flatnonzero((contact == 0.0).any(axis=1))[0])
        return run.time_s[k], names[int(np.argmax(contact[k] == 0.0))][:-len('_in_contact')]
    left = run['tyre_left']
    off = off_road(np.column_stack([left, run['tyre_right']])).any(axis=1)
    k = int(np.flatnonzero(off)[0])
    return run.time_s[k - 1] + run.step_s * left[k - 1] / (left[k - 1] - left[k]), 'left'


def main():
    """Simulate each lane change, run the look-ahead along it, print the tables."""
    for name, kind, amplitude, frequency, duration in CASES:
        vehicle = panhard_ros.load_vehicle(name)
        scenario = ScenarioSettings(scenario='lane_change', duration_s=duration,
                                    lateral_amplitude_m_per_s2=amplitude,
                                    lateral_frequency_hz=frequency)
        run = panhard_ros.simulate(vehicle, scenario, duration_s=duration, model=kind)
        lift_s, wheel = lift_time(run)
        lateral = run.model.lateral_input
        a_y = run.inputs[int(round(lift_s / run.step_s)), lateral]
        print(f'\n{name}, {kind}, lane change {amplitude:g} m/s^2 at {frequency:g} Hz: the '
              f'{wheel} wheel lifts at {lift_s:.3f} s (a_y {a_y:.2f} m/s^2)')
        leads = ' / '.join(f'{lead:g} s' for lead in LEADS_S)
        print('| inputs | horizon (s) | first warning, s before the lift | predicted lift - '
              f'actual (ms), {leads} before |')
        print('| --- | --- | --- | --- |')
        for how, index in (('extrapolated', lateral), ('held', None)):
            for horizon in HORIZONS_S:
                points = int(round(horizon / POINT_S))
                preview = (NonlinearRolloverPreview(run.model.model, horizon, points)
                           if run.model.nonlinear
                           else RolloverPreview(run.model.system, horizon, points))
                times, predicted = predictions_along(preview, run.states, run.inputs,
                                                     run.step_s, EVERY, index)
                warned = (times < lift_s) & np.isfinite(predicted)
                first = f'{lift_s - times[warned][0]:.2f}' if warned.any() else 'none'
                errors = []
                for lead in LEADS_S:
                    i = int(np.argmin(np.abs(times - (lift_s - lead))))   # the tick nearest
                    errors.append(f'{(predicted[i] - lift_s) * 1e3:.0f}'
                                  if np.isfinite(predicted[i]) else 'none')
                print(f'| {how} | {horizon:g} | {first} | {" / ".join(errors)} |')


if __name__ == '__main__':
    main()
