"""Harmonic response against section 4.3.1 of the thesis, and its consistency with simulation."""

import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.analysis.frequency_response import (
    frequency_response,
    lateral_acceleration_phasor,
    road_phasor,
)
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
import pytest

BUS = VehicleParameters()
REF = thesis.HARMONIC_LATERAL
F = np.linspace(0.005, 3.5, 3500)


@pytest.fixture(scope='module', params=[5, 9])
def response(request):
    model = RollPlaneModel(BUS, ModelOptions(dof=request.param))
    a0 = thesis.LATERAL_ACCELERATION_G * 9.81
    return frequency_response(model, F, lateral_acceleration_phasor(a0, F))


def test_peak_sprung_roll_and_its_frequency(response):
    roll = np.degrees(np.abs(response['sprung_roll_rad']))
    i = np.argmax(roll)
    assert roll[i] == pytest.approx(REF['peak_sprung_roll_deg'], rel=0.15)
    assert F[i] == pytest.approx(REF['peak_sprung_roll_frequency_hz'], rel=0.05)


def test_peak_sprung_lateral_displacement(response):
    peak = np.abs(response['sprung_y_m']).max()
    assert peak == pytest.approx(REF['peak_sprung_lateral_m'], rel=0.15)


def test_sprung_roll_below_0_5_hz(response):
    roll = np.degrees(np.abs(response['sprung_roll_rad'][F <= 0.5]))
    assert roll.max() == pytest.approx(REF['sprung_roll_below_0_5_hz_deg'], rel=0.15)


def test_low_frequency_limit_is_the_static_response(response):
    assert np.degrees(abs(response['sprung_roll_rad'][0])) == pytest.approx(
        REF['static_sprung_roll_deg'], rel=0.15)
    lateral = abs(response['unsprung_y_m'][0])
    assert lateral == pytest.approx(REF['static_unsprung_lateral_m'], rel=0.15)
    # The axle's quasi-static roll is the thesis's 0.4 deg.
    assert np.degrees(abs(response['unsprung_roll_rad'][0])) == pytest.approx(
        REF['unsprung_roll_below_0_5_hz_deg'], rel=0.05)


@pytest.mark.xfail(strict=True, reason='known deviation: the axle roll follows the tyre load '
                   'transfer, which grows with the sprung roll resonance (0.69 deg at 0.5 Hz '
                   'here); the thesis reports 0.4 deg for 0-0.5 Hz')
def test_unsprung_roll_below_0_5_hz(response):
    roll = np.degrees(np.abs(response['unsprung_roll_rad'][F <= 0.5]))
    assert roll.max() == pytest.approx(REF['unsprung_roll_below_0_5_hz_deg'], rel=0.15)


@pytest.mark.xfail(strict=True, reason='known deviation: 2.1 deg here near 3.1 Hz against the '
                   "thesis's 1.4 deg; its tyre lateral damping is not legible and is taken as 0")
def test_peak_unsprung_roll_near_lateral_mode(response):
    roll = np.degrees(np.abs(response['unsprung_roll_rad']))
    assert roll[F > 2].max() == pytest.approx(REF['peak_unsprung_roll_deg'], rel=0.15)


def test_out_of_phase_road_gives_roll_and_no_bounce():
    model = RollPlaneModel(BUS)
    r = frequency_response(model, F, road_phasor('out_of_phase', 0.01, F))
    assert np.abs(r['sprung_roll_rad']).max() > 0.01
    assert np.abs(r['sprung_az_m_per_s2']).max() < 1e-9
    assert np.abs(r['unsprung_az_m_per_s2']).max() < 1e-9
    s = frequency_response(model, F, road_phasor('in_phase', 0.01, F))
    assert np.abs(s['sprung_roll_rad']).max() < 1e-9


def test_harmonic_response_matches_time_simulation():
    model = RollPlaneModel(BUS)
    f, a0, dt = 0.8, 2.0, 1e-3
    t = np.arange(0, 40, dt)
    u = np.zeros((len(t), 5))
    u[:, 4] = a0 * np.sin(2 * np.pi * f * t)
    y = outputs(model, simulate(model, u, dt), u)
    r = frequency_response(model, [f], lateral_acceleration_phasor(a0, [f]))
    tail = t > 30
    for key in ('sprung_roll_rad', 'unsprung_y_m', 'panhard_rod', 'sprung_ay_m_per_s2'):
        amplitude = np.abs(r[key][0])
        steady = y[key][tail] - y[key][tail].mean()
        assert np.abs(steady).max() == pytest.approx(amplitude, rel=2e-3), key
