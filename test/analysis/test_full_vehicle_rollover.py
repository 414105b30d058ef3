"""analysis.full_vehicle_rollover: the whole vehicle's wheel lifts, tip-over and tilt table."""

from dataclasses import replace
import math

from panhard_ros.analysis import rollover as roll_plane
from panhard_ros.analysis.full_vehicle_rollover import rigid_bound, rollover
from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import FullVehicleParameters, load_full_vehicle
from panhard_ros.physics.parameters import load
from panhard_ros.resources import vehicle_config
import pytest


def truck(load_name=None):
    name = 'three_axle_truck' + (f'_load_{load_name}' if load_name else '')
    return load_full_vehicle(vehicle_config(f'{name}.yaml'))[0]


def stiffer(vehicle, factor):
    """Return the vehicle with every spring, tyre and lateral link `factor` times stiffer."""
    return replace(vehicle, axles=tuple(replace(
        a, spring_rate_n_per_m=a.spring_rate_n_per_m * factor,
        tyre_vertical_stiffness_n_per_m=a.tyre_vertical_stiffness_n_per_m * factor,
        tyre_lateral_stiffness_n_per_m=a.tyre_lateral_stiffness_n_per_m * factor,
        lateral_stiffness_n_per_m=a.lateral_stiffness_n_per_m * factor) for a in vehicle.axles))


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck'])
def test_a_one_axle_vehicle_has_the_roll_planes_thresholds(name):
    p = load(vehicle_config(name))[0]
    expected = roll_plane.thresholds(p)
    got = rollover(NonlinearFullVehicleModel(FullVehicleParameters.from_roll_plane(p)))
    assert [lift.wheel for lift in got.lifts] == ['axle_left']
    assert got.lifts[0].value == pytest.approx(expected.first_lift_m_per_s2, rel=1e-9)
    assert got.tip_over_m_per_s2 == pytest.approx(expected.tip_over_m_per_s2, rel=1e-9)
    assert got.tilt_lifts[0].value == pytest.approx(expected.tilt_lift_rad, rel=1e-9)
    assert got.rigid_bound_m_per_s2 == pytest.approx(expected.rigid_bound_m_per_s2, rel=1e-12)


def test_the_rigid_truck_tips_at_the_rigid_body_bound():
    """
    Issue 25 item 4: the last wheel's lift and the tip-over within 1e-4 of the bound.

    The bound's edge runs from the front's outer contact to the tandem's at its pivot (the
    walking beam bears as one support there). The tandem lifts first however stiff: uniform
    stiffening keeps each axle's share of the load transfer.
    """
    vehicle = truck('b')
    shortfalls = []
    for factor in (1e3, 1e4):
        r = rollover(NonlinearFullVehicleModel(stiffer(vehicle, factor)))
        bound = r.rigid_bound_m_per_s2
        last = r.lifts[-1]
        assert last.wheel == 'front_left'
        shortfall = (1 - last.value / bound, 1 - r.tip_over_m_per_s2 / bound,
                     1 - math.tan(r.tilt_tip_rad) / math.tan(r.rigid_tilt_rad))
        assert all(0 < s for s in shortfall)
        shortfalls.append(shortfall)
    assert max(shortfalls[-1]) < 1e-4
    # Compliance's first-order effect: ten times stiffer, a tenth of the shortfall.
    assert all(b / a == pytest.approx(10.0, rel=0.05) for a, b in zip(*shortfalls[::-1]))


@pytest.mark.parametrize('load_name', [None, 'a', 'b', 'e'], ids=['bare', 'a', 'b', 'e'])
def test_the_thresholds_stay_conditioned_up_to_a_million_times_stiffer(load_name):
    """x1e4 to x1e6: each threshold within 1e-4 of the rigid bound, the shortfall as 1/factor."""
    vehicle = truck(load_name)
    shortfalls = []
    for factor in (1e4, 1e5, 1e6):
        r = rollover(NonlinearFullVehicleModel(stiffer(vehicle, factor)))
        bound = r.rigid_bound_m_per_s2
        shortfall = (1 - r.lifts[-1].value / bound, 1 - r.tip_over_m_per_s2 / bound,
                     1 - math.tan(r.tilt_tip_rad) / math.tan(r.rigid_tilt_rad))
        assert all(0 < s < 1e-4 for s in shortfall), (factor, shortfall)
        shortfalls.append(shortfall)
    for stiff, stiffer_ in zip(shortfalls, shortfalls[1:]):
        assert all(a / b == pytest.approx(10.0, rel=1e-3) for a, b in zip(stiff, stiffer_))


@pytest.mark.parametrize('load_name', ['a', 'b', 'e'])
def test_the_compliant_truck_lifts_its_tandem_then_its_front_and_tips(load_name):
    vehicle = truck(load_name)
    model = NonlinearFullVehicleModel(vehicle)
    r = rollover(model)
    wheels = [lift.wheel for lift in r.lifts]
    assert sorted(wheels[:2]) == ['rear1_left', 'rear2_left'] and wheels[2] == 'front_left'
    tandem, front = r.axle_lifts()['rear1'], r.axle_lifts()['front']
    # The walking beam shares the tandem's load: its two wheels lift together.
    assert r.lifts[0].value == pytest.approx(r.lifts[1].value, rel=1e-8)
    assert tandem < front <= r.tip_over_m_per_s2 < 0.9 * r.rigid_bound_m_per_s2
    tilt = r.axle_lifts(tilt=True)
    assert tilt['rear1'] < tilt['front'] <= r.tilt_tip_rad < r.rigid_tilt_rad
    # A tilt table loads the vehicle with g sin(phi) along and g cos(phi) into it: its lifts
    # come a little later than tan(phi) = a_y / g would have them.
    g = vehicle.gravity_m_per_s2
    assert math.tan(tilt['rear1']) > tandem / g
    assert r.rigid_bound_m_per_s2 == pytest.approx(g * rigid_bound(model), rel=1e-12)
