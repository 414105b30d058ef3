"""analysis.compare: the comparison's figures, and both models on the same inputs."""

import numpy as np
from panhard_ros.analysis.compare import Figures, simulate_both, table
from panhard_ros.physics.parameters import VehicleParameters
import pytest


def test_the_table_reads_the_metric_figures():
    figures = {'sprung_roll_peak_deg': 2.0, 'peak_abs_load_transfer_ratio': 1.0,
               'min_tyre_force_n': -2.0, 'time_with_tyre_lift_off_s': 0.04, 'tyre_lift_offs': 2}
    f = Figures.from_metrics(figures)
    assert f == Figures(2.0, 1.0, -2e-3, 0.04, 2)
    assert '| lift-offs | 2 | 2 |' in table(f, f)
    # The nonlinear integrator's located lift-offs count where it gives them.
    events = {'lift_offs_left': 3, 'lift_offs_right': 1}
    assert Figures.from_metrics(figures, events).lift_offs == 4


def test_both_models_agree_in_small_motion_and_part_where_a_wheel_lifts():
    dt = 1e-3
    grid = np.arange(0.0, 2.0 + dt / 2, dt)
    u = np.zeros((len(grid), 5))
    u[:, 4] = 0.01 * 9.81 * np.sin(2 * np.pi * 0.5 * grid)
    runs = simulate_both(VehicleParameters(), grid, u, dt)
    small = {k: r['figures'] for k, r in runs.items()}
    # 0.01 g: the nonlinear model's geometric terms stiffen the roll by about 1 % (its modes).
    assert small['nonlinear'].peak_roll_deg == pytest.approx(small['linear'].peak_roll_deg,
                                                             rel=0.03)
    assert small['nonlinear'].lift_offs == small['linear'].lift_offs == 0
    u[:, 0] = np.where((grid > 0.5) & (grid < 0.6), -0.06 * np.sin(np.pi * (grid - 0.5) / 0.1),
                       0.0)
    runs = simulate_both(VehicleParameters(), grid, u, dt)
    hop = {k: r['figures'] for k, r in runs.items()}
    assert hop['linear'].min_tyre_force_kn < 0.0 == hop['nonlinear'].min_tyre_force_kn
    assert runs['nonlinear']['counts']['lift_offs_left'] == hop['nonlinear'].lift_offs >= 1
