"""analysis.metrics: the one figure set, its lift-off rule, and figures taken in blocks."""

import math

import numpy as np
from panhard_ros.analysis.metrics import (lift_off_count, lift_offs, LTR_WARNING_THRESHOLD,
                                          off_road, OUTPUTS, RunMetrics)
from panhard_ros.engine.session import SESSION_PARAMETERS
import pytest


def rows(n=10, seed=0):
    rng = np.random.default_rng(seed)
    y = rng.normal(size=(n, len(OUTPUTS)))
    y[:, OUTPUTS.index('tyre_right')] = 7.0
    return y


def test_each_stretch_off_the_road_counts_once_and_zero_is_off():
    y = rows()
    y[:, OUTPUTS.index('tyre_left')] = [5, 3, 0, -2, 1, 4, 0, 0, 2, 3]
    y[:, OUTPUTS.index('sprung_roll_rad')] = np.radians(np.linspace(-2, 1, 10))
    m = RunMetrics(0.01)
    m.add(y)
    f = m.figures()
    assert f['tyre_lift_offs'] == 2 and f['time_with_tyre_lift_off_s'] == pytest.approx(0.04)
    assert f['min_tyre_force_n'] == -2.0 and f['peak_abs_load_transfer_ratio'] == 1.0
    assert f['sprung_roll_peak_deg'] == pytest.approx(2.0)
    assert off_road(0.0) and off_road(-1e-9) and not off_road(1e-9)


def test_figures_taken_in_blocks_are_the_whole_runs():
    y = rows(3000, seed=4)
    y[:, OUTPUTS.index('tyre_left')] = np.sin(np.arange(3000) / 37.0)
    whole = RunMetrics(1e-3)
    whole.add(y)
    parts = RunMetrics(1e-3)
    for a, b in [(0, 1), (1, 700), (700, 701), (701, 3000)]:
        parts.add(y[a:b])
    fw, fp = whole.figures(), parts.figures()
    assert fw.keys() == fp.keys()
    for key in fw:
        assert fp[key] == pytest.approx(fw[key], rel=1e-12, abs=1e-12), key
    sides = [OUTPUTS.index('tyre_left'), OUTPUTS.index('tyre_right')]
    assert fw['tyre_lift_offs'] == lift_offs(off_road(y[:, sides])) > 0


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


def test_the_integrators_located_count_stands_where_given():
    assert lift_off_count({'tyre_lift_offs': 2}) == 2
    assert lift_off_count({'tyre_lift_offs': 2},
                          {'lift_offs_left': 3, 'lift_offs_right': 2}) == 5


def test_the_threshold_is_one_constant_the_node_declares():
    spec = {s.name: s for s in SESSION_PARAMETERS}['rollover.ltr_warning_threshold']
    assert spec.default == LTR_WARNING_THRESHOLD == 0.8
    y = rows()
    y[:, OUTPUTS.index('tyre_left')] = [1, 0.1, 0.05, 1, 1, 1, 1, 1, 1, 1]   # |LTR| 0.97, 0.99
    m = RunMetrics(0.5)
    m.add(y)
    assert m.figures()['time_above_ltr_threshold_s'] == 1.0
    assert math.isclose(m.figures()['ltr_threshold'], 0.8)
