"""Deterministic excitations: lane change, ramps, harmonic roads, potholes, CSV records."""

import numpy as np
from panhard_ros.excitation import deterministic as ex
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
import pytest

G = 9.81


def test_lane_change_and_steady_turn():
    t = np.arange(0, 10, 0.001)
    a = ex.harmonic_lateral(t, 0.3 * G, 0.3)
    assert a.max() == pytest.approx(0.3 * G, rel=1e-6) and a[0] == 0.0
    ramp = ex.steady_turn(t, 2.0, ramp_s=4.0, start_s=1.0)
    assert ramp[t < 1.0].max() == 0.0 and ramp[t >= 5.0].min() == 2.0
    assert ramp[np.searchsorted(t, 3.0)] == pytest.approx(1.0, abs=1e-3)
    with pytest.raises(ValueError, match='ramp_s = 0'):
        ex.steady_turn(t, 1.0, 0)


def test_harmonic_road_phases_and_rates():
    t = np.arange(0, 2, 0.001)
    left, right, lr, rr = ex.harmonic_road(t, 0.01, 2.0, 'out_of_phase')
    np.testing.assert_allclose(right, -left)
    np.testing.assert_allclose(np.gradient(left, t)[5:-5], lr[5:-5], rtol=0, atol=2e-4)
    left, right, _, _ = ex.harmonic_road(t, 0.01, 2.0, 'in_phase')
    np.testing.assert_array_equal(left, right)
    with pytest.raises(ValueError, match="kind = 'sideways'"):
        ex.harmonic_road(t, 0.01, 2.0, 'sideways')


def test_pothole_depth_duration_and_side():
    """Seeds 001/002: 25 mm deep, 200 mm long, at 60 km/h lasts 12 ms."""
    speed = 60 / 3.6
    t = np.arange(0, 0.1, 1e-4)
    left, right, lr, rr = ex.pothole(t, 0.025, 0.2, speed, start_s=0.05, side='left')
    assert right.max() == right.min() == 0.0
    assert left.min() == pytest.approx(-0.025, rel=1e-3)
    inside = t[left < 0]
    assert inside[-1] - inside[0] == pytest.approx(0.2 / speed, abs=2e-4)
    assert np.trapezoid(lr, t) == pytest.approx(0.0, abs=1e-5)   # back to the road
    both = ex.pothole(t, 0.05, 0.5, 80 / 3.6, start_s=0.01, side='both')
    np.testing.assert_array_equal(both[0], both[1])
    with pytest.raises(ValueError, match='depth_m = -0.025'):
        ex.pothole(t, -0.025, 0.2, speed)
    with pytest.raises(ValueError, match="side = 'middle'"):
        ex.pothole(t, 0.025, 0.2, speed, side='middle')


def test_one_sided_pothole_rolls_the_vehicle_toward_it():
    model = RollPlaneModel(VehicleParameters())
    dt = 1e-3
    t = np.arange(0, 1.0, dt)
    road = ex.pothole(t, 0.025, 0.5, 60 / 3.6, start_s=0.1, side='left')
    u = ex.model_inputs(len(t), road=road)
    y = outputs(model, simulate(model, u, dt), u)
    assert y['unsprung_roll_rad'].min() < -1e-3        # the left side drops
    assert y['tyre_left'].min() < y['tyre_right'].min()


def test_csv_record_roundtrip_and_errors(tmp_path):
    good = tmp_path / 'road.csv'
    good.write_text('time_s,left_m,right_m,lateral_acceleration_m_per_s2\n'
                    '0.0,0.0,0.0,0.0\n0.01,0.001,-0.002,0.5\n0.02,0.002,-0.001,1.0\n')
    t, left, right, lateral = ex.load_csv(good)
    np.testing.assert_allclose(t, [0, 0.01, 0.02])
    np.testing.assert_allclose(lateral, [0, 0.5, 1.0])
    plain = tmp_path / 'plain.csv'
    plain.write_text('time_s,left_m,right_m\n0,0,0\n1,0.01,0\n')
    assert ex.load_csv(plain)[3] is None
    cases = {
        'time_s,left_m\n0,0\n1,0\n': 'missing column',
        'time_s,left_m,right_m\n0,0,0\n1,x,0\n': "road.csv:3: left_m = 'x' is not a number",
        'time_s,left_m,right_m\n0,0,0\n1,nan,0\n': 'is not finite',
        'time_s,left_m,right_m\n0,0,0\n0,0,0\n': 'does not increase',
        'time_s,left_m,right_m\n0,0,0\n': 'at least two rows',
    }
    for text, fragment in cases.items():
        bad = tmp_path / 'road.csv'
        bad.write_text(text)
        with pytest.raises(ValueError, match=fragment.replace('(', r'\(')):
            ex.load_csv(bad)
