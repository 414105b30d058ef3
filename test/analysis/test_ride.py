"""ISO 2631-1 weightings and ride figures, streamed in chunks, against closed forms."""

import numpy as np
from panhard_ros.analysis.ride import (
    periodic_hann,
    SignalFigures,
    StreamingWelch,
    WeightedSignal,
    weighting_analog,
    weighting_sos,
)
import pytest
from scipy import signal

# ISO 2631-1:1997, Table 3 (weighting factors).
ISO_TABLE = [('Wk', 1.0, 0.482), ('Wk', 4.0, 0.967), ('Wk', 8.0, 1.036), ('Wd', 1.0, 1.011),
             ('Wd', 2.0, 0.890)]


@pytest.mark.parametrize('kind,f,factor', ISO_TABLE)
def test_weighting_factors(kind, f, factor):
    _, h = signal.sosfreqz(weighting_sos(kind, 1000.0), [f], fs=1000.0)
    assert abs(h[0]) == pytest.approx(factor, rel=0.01)


@pytest.mark.parametrize('kind', ['Wk', 'Wd'])
@pytest.mark.parametrize('fs', [100.0, 1000.0])
def test_sections_are_the_bilinear_transform_of_the_whole_weighting(kind, fs):
    # Factor by factor, as scipy.signal transforms the product: the same response to rounding.
    z, p, k = signal.tf2zpk(*weighting_analog(kind))
    f = np.geomspace(0.05, 0.49 * fs, 400)
    _, whole = signal.freqz_zpk(*signal.bilinear_zpk(z, p, k, fs), f, fs=fs)
    _, sections = signal.sosfreqz(weighting_sos(kind, fs), f, fs=fs)
    np.testing.assert_allclose(sections, whole, rtol=1e-9)


def test_band_limiting():
    for kind in ('Wk', 'Wd'):
        _, h = signal.sosfreqz(weighting_sos(kind, 1000.0), [0.05, 200.0], fs=1000.0)
        assert abs(h[0]) < 0.02 and abs(h[1]) < 0.1


def test_figures_of_a_sine_and_chunking():
    fs, amp, f, seconds = 1000.0, 2.0, 3.0, 20.0
    t = np.arange(0, seconds, 1 / fs)
    x = amp * np.sin(2 * np.pi * f * t)
    whole, chunked = SignalFigures(fs), SignalFigures(fs)
    whole.add(x)
    for part in np.array_split(x, 37):
        chunked.add(part)
    assert whole.rms == pytest.approx(amp / np.sqrt(2), rel=1e-6)
    assert whole.peak == pytest.approx(amp, rel=1e-6)
    assert whole.crest_factor == pytest.approx(np.sqrt(2), rel=1e-5)
    assert whole.vdv == pytest.approx(amp * (3 * seconds / 8) ** 0.25, rel=1e-4)
    assert whole.mtvv == pytest.approx(amp / np.sqrt(2), rel=1e-3)
    for name in ('rms', 'peak', 'vdv', 'mtvv'):
        assert getattr(chunked, name) == pytest.approx(getattr(whole, name), rel=1e-12)


def test_mtvv_catches_a_one_second_burst():
    fs = 100.0
    x = np.zeros(3000)
    x[1000:1100] = 3.0
    fig = SignalFigures(fs)
    for part in np.array_split(x, 7):
        fig.add(part)
    assert fig.mtvv == pytest.approx(3.0)
    assert fig.rms == pytest.approx(3.0 * np.sqrt(100 / 3000))


def test_weighted_signal_streams_like_a_single_filter():
    fs = 500.0
    x = np.random.default_rng(0).normal(size=5000)
    ws = WeightedSignal('Wk', fs)
    y = np.concatenate([ws.add(p) for p in np.array_split(x, 11)])
    np.testing.assert_allclose(y, signal.sosfilt(weighting_sos('Wk', fs), x), atol=1e-12)
    single = WeightedSignal('Wk', fs)   # sample by sample: the two samples carried
    np.testing.assert_allclose([single.add([v])[0] for v in x[:300]], y[:300], rtol=0, atol=0)


@pytest.mark.parametrize('n', [7, 1000, 1024, 8192])
def test_periodic_hann_is_scipys_window_to_the_bit(n):
    assert np.array_equal(periodic_hann(n), signal.get_window('hann', n))


def test_streaming_welch_matches_scipy():
    fs = 200.0
    x = np.random.default_rng(1).normal(size=(20000, 2))
    w = StreamingWelch(2, fs, segment=1024)
    for part in np.array_split(x, 13):
        w.add(part)
    f, p = signal.welch(x[:, 0], fs=fs, nperseg=1024, detrend='constant')
    np.testing.assert_allclose(w.frequency_hz, f)
    np.testing.assert_allclose(w.csd()[:, 0, 0].real, p, rtol=1e-9)
    # Up to a frequency: those bins, the same figures.
    low = StreamingWelch(2, fs, segment=1024, max_frequency_hz=30.0)
    low.add(x)
    kept = f <= 30.0
    np.testing.assert_allclose(low.frequency_hz, f[kept])
    np.testing.assert_allclose(low.csd(), w.csd()[kept], rtol=1e-12)
