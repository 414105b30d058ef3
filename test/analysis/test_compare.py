"""analysis.compare: a run's figures, and both models on the same inputs."""

import numpy as np
from panhard_ros.analysis.compare import figures, lift_offs, simulate_both, table
from panhard_ros.physics.parameters import VehicleParameters
import pytest


def test_figures_count_each_stretch_off_the_road_once():
    t = np.arange(10) * 0.01
    left = np.array([5, 3, 0, -2, 1, 4, 0, 0, 2, 3], float)
    right = np.full(10, 7.0)
    f = figures(t, np.radians(np.linspace(-2, 1, 10)), left, right)
    assert f.lift_offs == 2 and f.time_wheel_off_s == pytest.approx(0.04)
    assert f.min_tyre_force_kn == pytest.approx(-2e-3) and f.peak_abs_ltr == 1.0
    assert f.peak_roll_deg == pytest.approx(2.0)
    assert '| lift-offs | 2 | 2 |' in table(f, f)


def test_lift_offs_counted_in_blocks_are_the_whole_records():
    rng = np.random.default_rng(3)
    off = rng.random((500, 2)) < 0.3
    whole = lift_offs(off)
    assert whole == sum(int(np.count_nonzero(np.diff(np.r_[0, side.astype(int)]) == 1))
                        for side in off.T)
    cuts = [0, 1, 2, 77, 78, 300, 499, 500]
    blocks = sum(lift_offs(off[a:b], None if a == 0 else off[a - 1])
                 for a, b in zip(cuts[:-1], cuts[1:]))
    assert blocks == whole
    assert lift_offs(np.ones((3, 2), bool)) == 2               # off from the first step
    assert lift_offs(np.ones((3, 2), bool), [True, False]) == 1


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
