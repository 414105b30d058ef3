"""
Random road profiles under the two tyre tracks: spectra and synthesis.

A `RoadSpectrum` gives the one-sided temporal PSD G(f) of each track's elevation (m^2/Hz, so that
the variance is the integral of G over f >= 0) at a forward speed, and the left/right cross-
spectral density. Two families:

- the thesis's exponential PSD (Yin 1997 eq. 3.25, Table 3.1), Phi(omega) = (sigma^2 / pi) alpha u
  / (omega^2 + (alpha u)^2), read as a two-sided density in omega whose variance is sigma^2; the
  right track is the left with a random phase 2 pi (0.5 - rnd) per frequency line (eq. 3.26);
- ISO 8608 classes A-H, Gd(n) = Gd(n0) (n / n0)^-2 with n0 = 0.1 cycle/m and the class means, with
  a   left/right coherency gamma(Omega) = [1 + (Omega B / Omega_p)^w]^-p (Loehe and Zehelein 2005;
  class constants as in Project Chrono's RandomSurfaceTerrain, classes F-H taking class E's).

`synthesize` draws a stationary Gaussian record with these spectra by inverse FFT (periodic over
its length, so its rate is exact), deterministic for a seed.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

# Yin 1997, Table 3.1: (roughness coefficient alpha in 1/m, rms elevation sigma in m).
THESIS_ROADS = {
    'smooth': (0.15, 0.0033),
    'medium': (0.2, 0.0056),
    'rough': (0.4, 0.012),
}

ISO8608_N0_CYCLE_PER_M = 0.1
# ISO 8608 class means of Gd(n0), m^3.
ISO8608_CLASSES = {c: 16e-6 * 4**i for i, c in enumerate('ABCDEFGH')}
# Coherency constants (Omega_p in rad/m, p), exponent w = 2 and track exponent 1.
_COHERENCE = {'A': (8.5, 3.5), 'B': (5.3, 2.2), 'C': (3.0, 1.3), 'D': (1.6, 0.8), 'E': (0.8, 0.5)}


@dataclass(frozen=True)
class RoadSpectrum:
    """Two-track road elevation spectrum at forward speed `speed_m_per_s`."""

    kind: str  # 'thesis' or 'iso8608'
    speed_m_per_s: float
    track_width_m: float
    roughness_coefficient_per_m: float = 0.0  # thesis
    sigma_m: float = 0.0  # thesis
    road_class: str = ''  # iso8608
    gd_n0_m3: float = 0.0  # iso8608
    seed: int = 0

    def psd(self, frequency_hz):
        """One-sided temporal PSD of either track's elevation, m^2/Hz."""
        f = np.asarray(frequency_hz, dtype=float)
        u = self.speed_m_per_s
        if self.kind == 'thesis':
            au = self.roughness_coefficient_per_m * u
            omega = 2 * np.pi * f
            # Two-sided per rad/s -> one-sided per Hz: times 2 (both signs) and 2 pi (d omega = 2
            # pi df).
            return 4 * np.pi * (self.sigma_m**2 / np.pi) * au / (omega**2 + au**2)
        n = f / u
        with np.errstate(divide='ignore'):
            g = np.where(n > 0, self.gd_n0_m3 * (n / ISO8608_N0_CYCLE_PER_M) ** -2.0, 0.0) / u
        return g

    def coherency(self, frequency_hz):
        """Real coherency gamma = Re(S_LR) / G of the two tracks; the thesis road's mean is 0."""
        f = np.asarray(frequency_hz, dtype=float)
        if self.kind == 'thesis':
            return np.zeros_like(f)
        omega_p, p = _COHERENCE.get(self.road_class, _COHERENCE['E'])
        spatial = 2 * np.pi * f / self.speed_m_per_s
        return (1.0 + (spatial * self.track_width_m / omega_p) ** 2) ** -p

    def cross_phase_rad(self, n_lines):
        """Draw the thesis's cross-slope phase per frequency line, 2 pi (0.5 - rnd), for a seed."""
        rng = np.random.default_rng([self.seed, 1])
        return 2 * np.pi * (0.5 - rng.random(n_lines))

    def spectral_matrix(self, frequency_hz, phase_rad=None):
        """
        2 x 2 cross-spectral matrix [[G, S_LR], [S_RL, G]] per frequency, shape (n, 2, 2).

        For the thesis road pass `phase_rad` (per frequency) to get the matrix of one realisation's
        phases; without it the expected matrix (uncorrelated tracks) is returned.
        """
        f = np.asarray(frequency_hz, dtype=float)
        g = self.psd(f)
        if self.kind == 'thesis' and phase_rad is not None:
            cross = g * np.exp(-1j * np.asarray(phase_rad))
        else:
            cross = g * self.coherency(f)
        s = np.empty(f.shape + (2, 2), dtype=complex)
        s[..., 0, 0] = g
        s[..., 1, 1] = g
        s[..., 0, 1] = cross
        s[..., 1, 0] = np.conj(cross)
        return s


def thesis_road(
    name: str, speed_m_per_s: float, track_width_m: float, seed: int = 0
) -> RoadSpectrum:
    """Exponential-PSD road of Table 3.1: 'smooth', 'medium' or 'rough'."""
    if name not in THESIS_ROADS:
        raise ValueError(f'road = {name!r}: must be one of {", ".join(THESIS_ROADS)}')
    _check_speed(speed_m_per_s)
    alpha, sigma = THESIS_ROADS[name]
    return RoadSpectrum(
        'thesis',
        speed_m_per_s,
        track_width_m,
        roughness_coefficient_per_m=alpha,
        sigma_m=sigma,
        seed=seed,
    )


def iso8608_road(
    road_class: str, speed_m_per_s: float, track_width_m: float, seed: int = 0
) -> RoadSpectrum:
    """ISO 8608 class A-H road (class mean of Gd(n0))."""
    if road_class not in ISO8608_CLASSES:
        raise ValueError(
            f'road_class = {road_class!r}: must be one of {", ".join(ISO8608_CLASSES)}'
        )
    _check_speed(speed_m_per_s)
    return RoadSpectrum(
        'iso8608',
        speed_m_per_s,
        track_width_m,
        road_class=road_class,
        gd_n0_m3=ISO8608_CLASSES[road_class],
        seed=seed,
    )


def _check_speed(speed_m_per_s):
    if not (np.isfinite(speed_m_per_s) and speed_m_per_s > 0):
        raise ValueError(f'speed_m_per_s = {speed_m_per_s!r}: must be positive and finite')


@dataclass(frozen=True)
class RoadRecord:
    """Synthesised elevations and rates of both tracks, sampled every dt_s from t = 0."""

    dt_s: float
    left_m: np.ndarray
    right_m: np.ndarray
    left_rate_m_per_s: np.ndarray
    right_rate_m_per_s: np.ndarray
    frequency_hz: np.ndarray  # the lines used
    line_variance_m2: np.ndarray  # G(f) df per line
    phase_rad: Optional[np.ndarray]  # thesis cross-slope phase per line, or None

    def inputs(self, lateral_acceleration_m_per_s2=None):
        """Model input matrix (samples, 5) with an optional lateral-acceleration record."""
        n = len(self.left_m)
        ay = (
            np.zeros(n)
            if lateral_acceleration_m_per_s2 is None
            else np.broadcast_to(lateral_acceleration_m_per_s2, (n,))
        )
        return np.column_stack(
            [self.left_m, self.right_m, self.left_rate_m_per_s, self.right_rate_m_per_s, ay]
        )


def synthesize(
    spectrum: RoadSpectrum,
    duration_s: float,
    dt_s: float,
    min_frequency_hz: float = 0.0,
    max_frequency_hz: Optional[float] = None,
) -> RoadRecord:
    """
    Draw a Gaussian two-track record with `spectrum` by inverse FFT, n = duration / dt samples.

    Lines lie at k / duration; those outside [min_frequency_hz, max_frequency_hz] (default Nyquist)
    are left out. Phases are uniform, drawn from the spectrum's seed; the right track is the left
    one shifted by the thesis's cross-slope phase, or mixed with its own phases by the ISO
    coherency.
    """
    n = int(round(duration_s / dt_s))
    if n < 4:
        raise ValueError(
            f'duration_s = {duration_s!r} with dt_s = {dt_s!r} gives fewer than 4 samples'
        )
    freq = np.fft.rfftfreq(n, dt_s)
    df = freq[1]
    fmax = freq[-1] if max_frequency_hz is None else max_frequency_hz
    keep = (freq > max(min_frequency_hz, 0.0)) & (freq <= fmax) & (freq < 0.5 / dt_s)
    g = np.where(keep, spectrum.psd(np.where(keep, freq, 1.0)), 0.0)
    var = g * df
    rng = np.random.default_rng([spectrum.seed, 0])
    # Each line a cosine of amplitude sqrt(2 G df) and uniform random phase (Shinozuka): the
    # record's line spectrum equals the target, and the sum of many lines is Gaussian.
    phase_left = np.exp(2j * np.pi * rng.random(len(freq)))
    amp = np.sqrt(var)
    left = amp * phase_left
    phase = None
    if spectrum.kind == 'thesis':
        phase = spectrum.cross_phase_rad(len(freq))
        right = left * np.exp(1j * phase)
    else:
        gamma = spectrum.coherency(freq)
        phase_own = np.exp(2j * np.pi * rng.random(len(freq)))
        right = amp * (gamma * phase_left + np.sqrt(np.clip(1.0 - gamma**2, 0.0, 1.0)) * phase_own)
    omega = 2j * np.pi * freq
    # x(t) = sum over lines of sqrt(2) Re(c e^{i w t}) with |c|^2 = G df: irfft of c n / sqrt(2).
    scale = n / np.sqrt(2)
    series = [np.fft.irfft(spec * scale, n) for spec in (left, right, omega * left, omega * right)]
    return RoadRecord(
        dt_s,
        *series,
        frequency_hz=freq[keep],
        line_variance_m2=var[keep],
        phase_rad=None if phase is None else phase[keep],
    )
