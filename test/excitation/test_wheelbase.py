"""The wheelbase delay: what the front wheels meet reaches each axle behind x / v later."""

import numpy as np
from panhard_ros.excitation.wheelbase import track_at, wheel_inputs
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.stepping import ModalFilter
from panhard_ros.resources import config_path
import pytest

DT = 1e-3


def truck():
    return load_full_vehicle(config_path('three_axle_truck.yaml'))[0]


def pothole(t, start_s=0.2, length_s=0.03, depth_m=0.025):
    """Return a half-sine dip (the left track's, the right one level)."""
    inside = (t > start_s) & (t < start_s + length_s)
    return np.where(inside, -depth_m * np.sin(np.pi * (t - start_s) / length_s), 0.0)


def test_a_whole_number_of_steps_moves_the_samples_themselves():
    vehicle = truck()
    wheelbase = {a: vehicle.axles[0].x_m - axle.x_m for a, axle in zip(vehicle.axle_names,
                                                                       vehicle.axles)}
    speed = wheelbase['rear2'] / 0.409   # rear2 409 steps behind; rear1 not a whole number
    t = np.arange(1500) * DT
    left = pothole(t)
    u = wheel_inputs(vehicle, t, left, np.zeros_like(t), speed)
    names = [f'road_{a}_left_m' for a in vehicle.axle_names]
    front, rear1, rear2 = (u[:, vehicle_index(vehicle, n)] for n in names)
    assert np.array_equal(front, left)
    assert np.array_equal(rear2[409:], left[:-409]) and not rear2[:409].any()
    delays = vehicle.axle_delays_s(speed)
    assert delays[2] == pytest.approx(0.409, rel=1e-12)
    # rear1 is 5.5/6.848 of that: between samples, the track's own linear interpolant.
    steps = delays[1] / DT
    assert abs(steps - round(steps)) > 0.01
    assert rear1 == pytest.approx(np.interp(t - delays[1], t, left, left=0.0), abs=1e-15)
    # The pothole's start reaches each axle its delay later, to the step.
    first = [int(np.flatnonzero(track)[0]) for track in (front, rear1, rear2)]
    assert first[2] - first[0] == 409
    # Between samples: from the first step after the front's last level sample has arrived.
    assert first[1] == int(np.floor(first[0] - 1 + steps)) + 1


def vehicle_index(vehicle, name):
    return FullVehicleModel(vehicle).input_names.index(name)


def test_the_rear_axles_respond_to_their_road_from_their_delay_on():
    vehicle = truck()
    model = FullVehicleModel(vehicle)
    speed = 60 / 3.6
    t = np.arange(1200) * DT
    left = pothole(t)
    u = wheel_inputs(vehicle, t, left, np.zeros_like(t), speed)
    front_only = u.copy()
    for axle in ('rear1', 'rear2'):
        for key in (f'road_{axle}_left_m', f'road_rate_{axle}_left_m_per_s'):
            front_only[:, model.input_names.index(key)] = 0.0
    runner = ModalFilter(model.system.discretize(DT))
    x, x_front = (runner.run(model.static_state(), rows) for rows in (u, front_only))
    differs = np.flatnonzero(np.abs(x - x_front).max(axis=1) > 0)
    arrives = int(np.flatnonzero(u[:, model.input_names.index('road_rear1_left_m')])[0])
    assert differs[0] == arrives


def test_the_slope_is_the_rate_unless_rates_are_given():
    t = np.arange(6) * 0.5
    values = np.array([0.0, 1.0, 3.0, 3.0, 2.0, 2.0])
    value, rate = track_at(t, values, np.array([-1.0, 0.25, 0.5, 1.75, 9.0]))
    assert value.tolist() == [0.0, 0.5, 1.0, 2.5, 2.0]
    assert rate.tolist() == [0.0, 2.0, 4.0, -2.0, 0.0]
    value, rate = track_at(t, values, np.array([0.25]), rates=np.arange(6.0))
    assert rate.tolist() == [0.5]


def test_a_speed_must_be_positive():
    with pytest.raises(ValueError, match='speed_m_per_s = 0.0'):
        truck().axle_delays_s(0.0)
