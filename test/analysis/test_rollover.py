"""analysis.rollover: static rollover thresholds of the nonlinear model against the rigid bound."""

import math

import numpy as np
from panhard_ros.analysis.rollover import (
    BOTH_ON,
    equilibrium,
    first_lift,
    first_lift_state,
    newton,
    rigid_bound,
    thresholds,
)
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel
from panhard_ros.physics.parameters import load
from panhard_ros.physics.roll_plane import N_INPUTS
from panhard_ros.resources import vehicle_config
import pytest

STIFFER = (1e1, 1e2, 1e3, 1e4, 1e5, 1e6)   # tyres and springs this many times stiffer


def vehicle(name):
    return load(vehicle_config(name))[0]


def stiffer(p, factor):
    return p.with_values(spring_rate_n_per_m=p.spring_rate_n_per_m * factor,
                         tyre_vertical_stiffness_n_per_m=p.tyre_vertical_stiffness_n_per_m
                         * factor,
                         tyre_lateral_stiffness_n_per_m=p.tyre_lateral_stiffness_n_per_m
                         * factor)


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck'])
def test_a_stiffer_vehicle_approaches_the_rigid_body_bound_monotonically(name):
    # Compliance moves the cg outward by about (load / stiffness): the shortfall from b / h
    # falls as 1 / factor, so every figure rises towards the bound, within 1e-4 from 1e4 on.
    # Before the equilibria were solved conditioned, 1e4 came out 2e-3 low and 1e5 as 0.01 g.
    p = vehicle(name)
    bound = rigid_bound(p)
    g = p.gravity_m_per_s2
    shortfalls = []
    for factor in STIFFER:
        t = thresholds(stiffer(p, factor))
        shortfall = (1 - t.first_lift_m_per_s2 / g / bound, 1 - t.tip_over_m_per_s2 / g / bound,
                     1 - math.tan(t.tilt_lift_rad) / bound)
        assert all(value > 0 for value in shortfall), (factor, shortfall)
        if factor >= 1e4:
            assert max(shortfall) < 1e-4, (factor, shortfall)
        shortfalls.append(shortfall)
    for before, after in zip(shortfalls, shortfalls[1:]):
        assert all(a < b for a, b in zip(after, before)), (before, after)
        # ... and by the factor's ten, as compliance's first-order effect does.
        assert all(b / a == pytest.approx(10.0, rel=0.1) for a, b in zip(after, before))


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck', 'heavy_truck_offset_payload'])
def test_compliance_lowers_the_thresholds(name):
    p = vehicle(name)
    t = thresholds(p)
    assert t.first_lift_m_per_s2 < 0.99 * t.rigid_bound_m_per_s2
    assert t.tip_over_m_per_s2 >= t.first_lift_m_per_s2
    assert t.tilt_lift_rad < 0.99 * t.rigid_tilt_rad
    assert t.rigid_bound_m_per_s2 == pytest.approx(p.gravity_m_per_s2 * rigid_bound(p))


def test_friction_sets_the_inner_tyres_share_and_a_low_limit_slides_the_vehicle_first():
    # At the lift the inner tyre's load, and with it its friction, is zero: the outer one
    # carries the whole turn, whatever the limit; without a limit the inner one still pulls,
    # and the vehicle lifts later. Below the figure itself the outer tyre cannot hold the turn:
    # the vehicle slides before it rolls, which is an error naming the parameter.
    p = vehicle('highway_bus')
    lifts = {mu: first_lift(NonlinearRollPlaneModel(p.with_values(tyre_friction_coefficient=mu)))
             for mu in (0.0, 0.9, 1.0, 2.0)}
    assert lifts[0.9] == pytest.approx(lifts[1.0], rel=1e-9)
    assert lifts[2.0] == pytest.approx(lifts[1.0], rel=1e-9)
    assert lifts[0.0] > 1.01 * lifts[1.0]
    with pytest.raises(ValueError, match='tyre_friction_coefficient = 0.8'):
        thresholds(p.with_values(tyre_friction_coefficient=0.8))


def test_at_first_lift_the_outer_tyre_carries_the_vehicle():
    p = vehicle('highway_bus')
    model = NonlinearRollPlaneModel(p)
    lift, q = first_lift_state(model)
    weight = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_per_s2
    u = np.zeros(N_INPUTS)
    u[4] = lift
    x = np.concatenate([q, np.zeros(5)])
    loads = model.forces(x, u).tyre_vertical   # the unilateral tyres, modes by the state
    assert abs(loads[0]) < 1e-7 * weight
    assert loads[1] == pytest.approx(weight, rel=1e-7)
    # The tyres push the vehicle into the turn against its d'Alembert load: m a_y.
    pushed = model.forces(x, u).tyre_lateral.sum()
    assert pushed == pytest.approx(weight * lift / p.gravity_m_per_s2, rel=1e-7)
    # A little less and both wheels carry load; a little more and the inner one would pull.
    for factor, sign in ((0.999, 1), (1.001, -1)):
        u[4] = lift * factor
        q_near = equilibrium(model, u[4], BOTH_ON, q)
        assert sign * model.tyre_loads(np.concatenate([q_near, np.zeros(5)]), u, BOTH_ON)[0] > 0


def test_on_the_tilt_table_the_platform_carries_the_weight_rotated():
    # Tilted by phi the tyres carry W cos(phi) into the platform and W sin(phi) along it; the
    # springs keep their free lengths, so the body rises on them as the load into them falls.
    p = vehicle('highway_bus')
    model = NonlinearRollPlaneModel(p)
    weight = (p.sprung_mass_kg + p.unsprung_mass_kg) * p.gravity_m_per_s2
    phi = math.radians(20.0)
    tilted = model.on_tilt_table(phi)
    u = np.zeros(N_INPUTS)
    u[4] = p.gravity_m_per_s2 * math.sin(phi)
    q = equilibrium(tilted, u[4])
    forces = tilted.forces(np.concatenate([q, np.zeros(5)]), u)
    assert forces.tyre_vertical.sum() == pytest.approx(weight * math.cos(phi), rel=1e-9)
    assert forces.tyre_lateral.sum() == pytest.approx(weight * math.sin(phi), rel=1e-9)
    assert np.array_equal(tilted.spring_free_length_m, model.spring_free_length_m)
    level = equilibrium(tilted, 0.0)
    assert level[1] > equilibrium(model, 0.0)[1]   # the axle rises on its tyres
    assert model.on_tilt_table(0.0).parameter_vector.tolist() == model.parameter_vector.tolist()


def test_a_system_newton_does_not_solve_is_an_error_never_a_figure():
    with pytest.raises(ArithmeticError, match='no root: .*residual of 1.00e\\+00'):
        newton(lambda z: z ** 2 + 1.0, [0.5], 'no root')
    with pytest.raises(ArithmeticError, match='singular Jacobian'):
        newton(lambda z: np.array([1.0, 1.0]) + 0 * z, [0.0, 0.0], 'flat')
