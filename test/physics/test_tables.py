"""physics.tables: piecewise-linear force characteristics, their checks, energy and rate."""

import numpy as np
from panhard_ros.physics import parameters as P
from panhard_ros.physics import tables
import pytest
from scipy.integrate import quad

AIR = tables.Table.of([-0.1, -0.05, 0.0, 0.05, 0.1], [-36e3, -20e3, 0.0, 28e3, 70e3])


def test_values_interpolate_and_extend_along_the_end_segments():
    assert AIR.value(0.025) == pytest.approx(14e3)
    assert AIR.value(0.05) == pytest.approx(28e3)
    assert AIR.value(0.2) == pytest.approx(70e3 + 840e3 * 0.1)     # the last slope, 840 kN/m
    assert AIR.value(-0.3) == pytest.approx(-36e3 - 320e3 * 0.2)   # the first, 320 kN/m


def test_the_integral_is_the_area_under_the_characteristic():
    for a, b in ((0.0, 0.07), (0.0, -0.12), (-0.2, 0.25), (0.03, 0.03)):
        area = quad(AIR.value, a, b, points=AIR.x[(AIR.x > min(a, b)) & (AIR.x < max(a, b))])[0]
        assert AIR.integral(a, b) == pytest.approx(area, rel=1e-12, abs=1e-9)


def test_the_rate_at_rest_is_the_mean_slope_at_a_breakpoint():
    assert AIR.rate_at_zero() == pytest.approx(0.5 * (400e3 + 560e3))
    assert tables.Table.of([-1.0, 1.0], [-5.0, 5.0]).rate_at_zero() == pytest.approx(5.0)


@pytest.mark.parametrize('values, fragment', [
    ({'spring_table_compression_m': [-0.1, 0.1], 'spring_table_force_n': [1.0]},
     'same length (2 against 1)'),
    ({'spring_table_compression_m': [0.0], 'spring_table_force_n': [0.0]}, 'at least two'),
    ({'spring_table_compression_m': [0.1, -0.1], 'spring_table_force_n': [1.0, -1.0]},
     'spring_table_compression_m = [0.1, -0.1]: must be strictly increasing'),
    ({'spring_table_compression_m': [0.01, 0.1], 'spring_table_force_n': [1.0, 9.0]},
     'must span 0'),
    ({'spring_table_compression_m': [-0.1, 0.1], 'spring_table_force_n': [-1e3, 3e3]},
     'must pass through (0, 0); the force at 0 is 1000 N'),
    ({'spring_table_compression_m': [-0.1, 0.0, 0.1], 'spring_table_force_n': [1e3, 0.0, 3e3]},
     'spring_table_force_n = [1000.0, 0.0, 3000.0]: must rise strictly'),
    ({'damper_table_velocity_m_per_s': [-1.0, 0.0, 1.0], 'damper_table_force_n': [0.0, 0.0, -1.0]},
     'damper_table_force_n = [0.0, 0.0, -1.0]: must not fall'),
    ({'bump_stop_table_penetration_m': [0.01, 0.02], 'bump_stop_table_force_n': [0.0, 1e3]},
     'must start at (0, 0)'),
    ({'bump_stop_stiffness_n_per_m': 1e6, 'bump_stop_table_penetration_m': [0.0, 0.02],
      'bump_stop_table_force_n': [0.0, 1e3]}, 'a stiffness or a table, not both'),
    ({'rebound_stop_table_penetration_m': [0.0, float('nan')],
      'rebound_stop_table_force_n': [0.0, 1.0]}, 'must be finite'),
    ({'damper_table_force_n': 'soft'}, "damper_table_force_n = 'soft': expected a list"),
    ({'damper_table_force_n': [0.0, True]}, 'True is not one'),
])
def test_a_table_that_cannot_be_a_characteristic_is_refused_by_name(values, fragment):
    with pytest.raises(P.ParameterError) as caught:
        P.VehicleParameters(**values)
    assert fragment in str(caught.value)
    assert next(iter(values)).split('_table')[0] in str(caught.value)


def test_lists_from_yaml_or_ros_become_tuples_of_floats():
    vehicle = P.VehicleParameters(spring_table_compression_m=[-1, 0, 1],
                                  spring_table_force_n=np.array([-2e5, 0, 3e5]),
                                  damper_table_force_n=None)
    assert vehicle.spring_table_compression_m == (-1.0, 0.0, 1.0)
    assert type(vehicle.spring_table_force_n[0]) is float
    assert vehicle.damper_table_force_n == () and not vehicle.damper_table
    assert vehicle == P.VehicleParameters(spring_table_compression_m=(-1.0, 0.0, 1.0),
                                          spring_table_force_n=(-2e5, 0.0, 3e5))
