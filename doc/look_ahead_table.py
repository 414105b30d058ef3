"""
Print doc/nonlinear.md's table: the look-ahead's predicted wheel lift against when it happened.

The linear heavy truck (roll plane) in a lane change, a sin(2 pi f t) from rest (the thesis's
shape, at 0.2 Hz), at an amplitude that lifts its inner wheel (its tyre load reaches zero);
sim_node's look-ahead at every 10 ms tick (points every 50 ms), the inputs extrapolated (the
lateral acceleration at its slope over the tick before) or held, over several horizons:

    PYTHONPATH=. .venv/bin/python doc/look_ahead_table.py
"""

import numpy as np
import panhard_ros
from panhard_ros.analysis.metrics import off_road
from panhard_ros.analysis.rollover_preview import predictions_along, RolloverPreview
from panhard_ros.excitation.scenarios import ScenarioSettings
from panhard_ros.physics.roll_plane import LATERAL_ACCELERATION

AMPLITUDE_M_PER_S2 = 7.5
FREQUENCY_HZ = 0.2
HORIZONS_S = (0.25, 0.5, 1.0, 2.0)
LEADS_S = (1.0, 0.5, 0.25, 0.1)
POINT_S = 0.05
EVERY = 10


def main():
    """Simulate the lane change, run the look-ahead along it, print the table."""
    truck = panhard_ros.load_vehicle('heavy_truck')
    scenario = ScenarioSettings(scenario='lane_change', duration_s=3.0,
                                lateral_amplitude_m_per_s2=AMPLITUDE_M_PER_S2,
                                lateral_frequency_hz=FREQUENCY_HZ)
    run = panhard_ros.simulate(truck, scenario, duration_s=3.0)
    off = off_road(np.column_stack([run['tyre_left'], run['tyre_right']])).any(axis=1)
    k = int(np.flatnonzero(off)[0])
    left = run['tyre_left']
    lift_s = run.time_s[k - 1] + run.step_s * left[k - 1] / (left[k - 1] - left[k])
    print(f'heavy_truck, linear, lane change {AMPLITUDE_M_PER_S2:g} m/s^2 at {FREQUENCY_HZ:g} Hz: '
          'the inner '
          f'(left) wheel lifts at {lift_s:.3f} s (a_y {run.inputs[k, LATERAL_ACCELERATION]:.2f}'
          ' m/s^2)')
    print('| inputs | horizon (s) | first warning, s before the lift | predicted lift - actual '
          '(ms), ' + ' / '.join(f'{lead:g} s' for lead in LEADS_S) + ' before |')
    print('| --- | --- | --- | --- |')
    for how, lateral in (('extrapolated', LATERAL_ACCELERATION), ('held', None)):
        for horizon in HORIZONS_S:
            preview = RolloverPreview(run.model.system, horizon, int(round(horizon / POINT_S)))
            times, predicted = predictions_along(preview, run.states, run.inputs, run.step_s,
                                                 EVERY, lateral)
            before = times < lift_s
            warned = before & np.isfinite(predicted)
            first = f'{lift_s - times[warned][0]:.2f}' if warned.any() else 'none'
            errors = []
            for lead in LEADS_S:
                i = int(np.argmin(np.abs(times - (lift_s - lead))))   # the tick nearest
                errors.append(f'{(predicted[i] - lift_s) * 1e3:.0f}'
                              if np.isfinite(predicted[i]) else 'none')
            print(f'| {how} | {horizon:g} | {first} | {" / ".join(errors)} |')


if __name__ == '__main__':
    main()
