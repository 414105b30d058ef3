"""The seeds' pothole excitations: which wheels each pattern moves, and the trough."""

import numpy as np
from panhard_ros.excitation.potholes import (
    half_sine_trough, pattern_wheels, seed_pothole_inputs, SEED_POTHOLES,
)
from panhard_ros.physics.full_vehicle import input_names
from panhard_ros.physics.full_vehicle_parameters import FullVehicleParameters, load_full_vehicle
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.resources import config_path
import pytest


def truck():
    return load_full_vehicle(config_path('three_axle_truck.yaml'))[0]


def test_the_patterns_move_the_seeds_wheels():
    v = truck()
    assert pattern_wheels(v, 'I') == v.wheel_names
    assert pattern_wheels(v, 'III') == ('rear1_left', 'rear1_right', 'rear2_left', 'rear2_right')
    assert pattern_wheels(v, 'V') == ('front_left', 'rear1_left', 'rear2_left')
    with pytest.raises(ValueError, match="pattern = 'II'"):
        pattern_wheels(v, 'II')
    one = FullVehicleParameters.from_roll_plane(VehicleParameters())
    with pytest.raises(ValueError, match='no wheels behind'):
        pattern_wheels(one, 'V')


def test_the_trough_is_the_depth_midway_and_the_road_outside():
    start, end, depth = 11.3, 12.1, 0.025
    t = np.arange(10000, 14001) * 1e-3
    height, rate = half_sine_trough(t, start, end, depth)
    assert height.min() == pytest.approx(-depth, rel=1e-6)
    assert t[np.argmin(height)] == pytest.approx(0.5 * (start + end), abs=1e-3)
    outside = (t <= start) | (t >= end)
    assert not height[outside].any() and not rate[outside].any()
    # Its rate is its derivative.
    inside = ~outside
    assert np.gradient(height, t)[inside][5:-5] == pytest.approx(rate[inside][5:-5], abs=1e-4)


@pytest.mark.parametrize('case', list(SEED_POTHOLES))
def test_the_inputs_move_only_the_patterns_wheels(case):
    v = truck()
    names = input_names(v)
    t = np.arange(25001) * 1e-3
    u = seed_pothole_inputs(v, 'V', case, t)
    moved = {names[i] for i in np.flatnonzero(np.abs(u).max(axis=0))}
    assert moved == {f'road_{w}_m' for w in pattern_wheels(v, 'V')} | {
        f'road_rate_{w}_m_per_s' for w in pattern_wheels(v, 'V')}
    pothole = SEED_POTHOLES[case]
    deepest = u[:, names.index('road_front_left_m')].min()
    assert deepest == pytest.approx(-pothole.depth_m, rel=1e-4)
    with pytest.raises(ValueError, match="case = 'w10_60'"):
        seed_pothole_inputs(v, 'I', 'w10_60', t)
