"""Road spectra and their synthesis: the generated profiles have the spectra they claim."""

import numpy as np
from panhard_ros.excitation import road
import pytest
from scipy.signal import csd, welch

U = 110 / 3.6
TRACK = 2.06


def band_mean(f, p, lo, hi):
    sel = (f >= lo) & (f <= hi)
    return np.mean(p[sel])


@pytest.mark.parametrize('name', list(road.THESIS_ROADS))
def test_thesis_exponential_psd_integrates_to_sigma_squared(name):
    spec = road.thesis_road(name, U, TRACK)
    f = np.linspace(0, 2000, 2_000_001)
    variance = np.trapezoid(spec.psd(f), f)
    # The Lorentzian's tail beyond 2 kHz holds (2/pi) alpha u / omega_max of the variance.
    assert variance == pytest.approx(road.THESIS_ROADS[name][1] ** 2, rel=2e-3)


def test_iso8608_class_levels_and_slope():
    a = road.iso8608_road('A', 20.0, TRACK)
    c = road.iso8608_road('C', 20.0, TRACK)
    n0_freq = road.ISO8608_N0_CYCLE_PER_M * 20.0
    assert a.psd(n0_freq) * 20.0 == pytest.approx(16e-6)
    assert c.psd(n0_freq) / a.psd(n0_freq) == pytest.approx(16.0)
    assert a.psd(2 * n0_freq) / a.psd(n0_freq) == pytest.approx(0.25)


@pytest.mark.parametrize(
    'spectrum',
    [road.thesis_road('rough', U, TRACK, seed=3), road.iso8608_road('C', 25.0, TRACK, seed=4)],
    ids=['thesis-rough', 'iso-C'],
)
def test_synthesised_profile_has_its_target_psd(spectrum):
    """Welch estimate of each track within 15 % of the target, averaged over each octave band."""
    rec = road.synthesize(spectrum, 400.0, 0.005, min_frequency_hz=0.05)
    fs = 1 / rec.dt_s
    for track in (rec.left_m, rec.right_m):
        f, p = welch(track, fs=fs, nperseg=8192)
        for lo in (0.25, 0.5, 1, 2, 4, 8, 16, 32):
            target = band_mean(f, spectrum.psd(np.where(f > 0, f, 1)), lo, 2 * lo)
            assert band_mean(f, p, lo, 2 * lo) == pytest.approx(target, rel=0.15), lo
    assert np.var(rec.left_m) == pytest.approx(np.sum(rec.line_variance_m2), rel=1e-9)


def test_synthesised_rate_is_the_derivative():
    # Band-limited: the rate of a 1/f^2 road is white, beyond what a finite difference follows.
    rec = road.synthesize(road.thesis_road('medium', U, TRACK), 20.0, 0.001, max_frequency_hz=20.0)
    numeric = np.gradient(rec.left_m, rec.dt_s)
    scale = np.max(np.abs(rec.left_rate_m_per_s))
    assert np.max(np.abs(numeric - rec.left_rate_m_per_s)[10:-10]) < 0.02 * scale


def test_iso_tracks_have_the_coherency_of_the_model():
    spectrum = road.iso8608_road('B', 20.0, TRACK, seed=11)
    rec = road.synthesize(spectrum, 800.0, 0.01)
    f, pxy = csd(rec.left_m, rec.right_m, fs=100.0, nperseg=4096)
    _, pxx = welch(rec.left_m, fs=100.0, nperseg=4096)
    for lo in (0.5, 1.0, 2.0, 4.0):
        sel = (f >= lo) & (f <= 2 * lo)
        measured = np.sum(pxy[sel].real) / np.sum(pxx[sel])
        target = np.mean(spectrum.coherency(f[sel]))
        assert measured == pytest.approx(target, abs=0.08), lo


def test_thesis_cross_slope_keeps_each_track_spectrum():
    rec = road.synthesize(road.thesis_road('rough', U, TRACK, seed=2), 100.0, 0.01)
    assert np.var(rec.right_m) == pytest.approx(np.var(rec.left_m), rel=1e-9)
    assert abs(np.corrcoef(rec.left_m, rec.right_m)[0, 1]) < 0.5


def test_seed_makes_profiles_deterministic():
    a = road.synthesize(road.thesis_road('rough', U, TRACK, seed=5), 10.0, 0.01)
    b = road.synthesize(road.thesis_road('rough', U, TRACK, seed=5), 10.0, 0.01)
    c = road.synthesize(road.thesis_road('rough', U, TRACK, seed=6), 10.0, 0.01)
    np.testing.assert_array_equal(a.left_m, b.left_m)
    assert not np.allclose(a.left_m, c.left_m)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="road = 'bumpy'"):
        road.thesis_road('bumpy', U, TRACK)
    with pytest.raises(ValueError, match="road_class = 'Z'"):
        road.iso8608_road('Z', U, TRACK)
    with pytest.raises(ValueError, match='speed_m_per_s = -1'):
        road.iso8608_road('A', -1.0, TRACK)
