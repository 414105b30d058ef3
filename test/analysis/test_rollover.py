"""analysis.rollover: static rollover thresholds of the nonlinear model against the rigid bound."""

import math

import numpy as np
from panhard_ros.analysis.rollover import (
    _continued,
    _inner_load,
    first_lift,
    rigid_bound,
    thresholds,
)
from panhard_ros.model.nonlinear import NonlinearRollPlaneModel
from panhard_ros.model.parameters import load
from panhard_ros.resources import vehicle_config
import pytest

STIFFER = 1e3   # tyres and springs this many times stiffer: a rigid vehicle, to 1e-4


def vehicle(name):
    return load(vehicle_config(name))[0]


def rigid(p):
    return p.with_values(spring_rate_n_per_m=p.spring_rate_n_per_m * STIFFER,
                         tyre_vertical_stiffness_n_per_m=p.tyre_vertical_stiffness_n_per_m
                         * STIFFER,
                         tyre_lateral_stiffness_n_per_m=p.tyre_lateral_stiffness_n_per_m
                         * STIFFER)


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck'])
def test_a_rigid_vehicle_lifts_and_tips_at_the_rigid_body_bound(name):
    t = thresholds(rigid(vehicle(name)))
    for value in (t.first_lift_m_per_s2, t.tip_over_m_per_s2):
        assert value == pytest.approx(t.rigid_bound_m_per_s2, rel=1e-3)
    assert math.tan(t.tilt_lift_rad) == pytest.approx(math.tan(t.rigid_tilt_rad), rel=1e-3)


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck', 'heavy_truck_offset_payload'])
def test_compliance_lowers_the_thresholds(name):
    p = vehicle(name)
    t = thresholds(p)
    assert t.first_lift_m_per_s2 < 0.99 * t.rigid_bound_m_per_s2
    assert t.tip_over_m_per_s2 >= t.first_lift_m_per_s2
    assert t.tilt_lift_rad < 0.99 * t.rigid_tilt_rad
    assert t.rigid_bound_m_per_s2 == pytest.approx(p.gravity_m_per_s2 * rigid_bound(p))


def test_at_first_lift_the_outer_tyre_carries_the_vehicle():
    p = vehicle('highway_bus')
    model = NonlinearRollPlaneModel(p)
    lift = first_lift(model)
    inner, q = _inner_load(model, lift, _continued(model, lift))
    weight = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_per_s2
    assert 0.0 <= inner < 1e-6 * weight
    x = np.concatenate([q, np.zeros(5)])
    u = np.zeros(5)
    u[4] = lift
    assert model.forces(x, u).tyre_vertical[1] == pytest.approx(weight, rel=1e-6)
    # A little more and there is no equilibrium with both wheels down.
    try:
        loaded = _inner_load(model, lift * 1.001, q)[0]
    except ArithmeticError:
        loaded = 0.0
    assert loaded <= 0.0
