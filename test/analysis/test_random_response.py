"""Random-road response: the variance from H S H^H against a time simulation of the same road."""

import numpy as np
from panhard_ros.analysis.random_response import road_response_psd, variance
from panhard_ros.excitation import road
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
import pytest

BUS = VehicleParameters()
U = 110 / 3.6
KEYS = ('sprung_roll_rad', 'sprung_y_m', 'sprung_az_m_per_s2', 'unsprung_roll_rad', 'tyre_left')


@pytest.mark.parametrize(
    'spectrum',
    [road.thesis_road('rough', U, 2 * BUS.half_tyre_track_m, seed=1),
     road.iso8608_road('C', U, 2 * BUS.half_tyre_track_m, seed=2)],
    ids=['thesis-rough', 'iso-C'],
)
def test_psd_variance_matches_time_domain(spectrum):
    model = RollPlaneModel(BUS)
    period, dt = 200.0, 1e-3
    rec = road.synthesize(spectrum, period, dt, min_frequency_hz=0.02, max_frequency_hz=50.0)
    # Two periods of the periodic record: the second is the steady state.
    u = np.vstack([rec.inputs(), rec.inputs()])
    y = outputs(model, simulate(model, u, dt), u)
    n = len(rec.left_m)
    phase = rec.phase_rad
    psd = road_response_psd(model, spectrum, rec.frequency_hz, phase)
    expected = road_response_psd(model, spectrum, rec.frequency_hz)
    df = rec.frequency_hz[1] - rec.frequency_hz[0]
    for key in KEYS:
        measured = np.var(y[key][n:])
        # The same lines and phases: the PSD sum is the record's variance (up to the ISO mixing).
        predicted = np.sum(psd[key]) * df
        tol = 0.01 if spectrum.kind == 'thesis' else 0.15
        assert measured == pytest.approx(predicted, rel=tol), key
        assert measured == pytest.approx(np.sum(expected[key]) * df, rel=0.3), key


def test_variance_helper_integrates():
    f = np.linspace(0, 10, 1001)
    assert variance(np.ones_like(f), f) == pytest.approx(10.0)
