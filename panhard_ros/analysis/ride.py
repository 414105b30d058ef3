"""
Ride and handling figures of time series, computed chunk by chunk so memory does not grow.

ISO 2631-1 frequency weightings as the product of band limiting (high pass f1 = 0.4 Hz, low pass
f2 = 100 Hz, Q = 1/sqrt 2), the acceleration-velocity transition and, for Wk, the upward step:
Wk (vertical) f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91;
Wd (lateral) f3 = f4 = 2.0 Hz, Q4 = 0.63. Digital filters by the bilinear transform. Figures:
rms, peak, crest factor (peak over rms of the same, weighted, signal), VDV = (integral a^4 dt)^1/4,
MTVV (largest running 1 s rms).

The filters and spectra need numpy and BLAS only: scipy.signal's import costs about a second, more
than a replay's figures.
"""

import numpy as np
from scipy.linalg.blas import dtbsv

WEIGHTINGS = {
    'Wk': {'f3': 12.5, 'f4': 12.5, 'q4': 0.63, 'f5': 2.37, 'q5': 0.91, 'f6': 3.35, 'q6': 0.91},
    'Wd': {'f3': 2.0, 'f4': 2.0, 'q4': 0.63},
}


def weighting_factors(kind: str) -> list:
    """Analog weighting H(s) as its factors, (numerator, denominator) polynomials in s."""
    if kind not in WEIGHTINGS:
        raise ValueError(f'weighting = {kind!r}: must be one of {", ".join(WEIGHTINGS)}')
    c = WEIGHTINGS[kind]
    w1, w2 = 2 * np.pi * 0.4, 2 * np.pi * 100.0
    q1 = 1 / np.sqrt(2)
    w3, w4 = 2 * np.pi * c['f3'], 2 * np.pi * c['f4']
    factors = [([1.0, 0.0, 0.0], [1.0, w1 / q1, w1 ** 2]),       # band limiting: high pass
               ([w2 ** 2], [1.0, w2 / q1, w2 ** 2]),              # and low pass
               ([1 / w3, 1.0], [1 / w4 ** 2, 1 / (c['q4'] * w4), 1.0])]   # a-v transition
    if 'f5' in c:
        w5, w6 = 2 * np.pi * c['f5'], 2 * np.pi * c['f6']
        # Upward step (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2): gain (f5/f6)^2 = 0.5 at
        # low frequency and 1 above f6, which gives Wk = 0.482 at 1 Hz and 1.036 at 8 Hz.
        factors.append(([1.0, w5 / c['q5'], w5 ** 2], [1.0, w6 / c['q6'], w6 ** 2]))
    return factors


def weighting_analog(kind: str):
    """Analog weighting H(s) as (numerator, denominator) polynomials in s."""
    num, den = np.array([1.0]), np.array([1.0])
    for factor_num, factor_den in weighting_factors(kind):
        num, den = np.polymul(num, factor_num), np.polymul(den, factor_den)
    return num, den


def weighting_sos(kind: str, fs_hz: float) -> np.ndarray:
    """
    Second-order sections of the weighting at sampling rate fs_hz (bilinear transform).

    One section per analog factor, rows [b0, b1, b2, 1, a1, a2] as scipy.signal's sos: the
    bilinear transform of the product is the product of the factors' transforms.
    """
    k = 2.0 * fs_hz
    sections = []
    for num, den in weighting_factors(kind):
        b2, b1, b0 = np.pad(np.asarray(num, float), (3 - len(num), 0))
        a2, a1, a0 = np.pad(np.asarray(den, float), (3 - len(den), 0))
        b = [b2 * k * k + b1 * k + b0, 2.0 * (b0 - b2 * k * k), b2 * k * k - b1 * k + b0]
        a = [a2 * k * k + a1 * k + a0, 2.0 * (a0 - a2 * k * k), a2 * k * k - a1 * k + a0]
        sections.append(np.array(b + a) / a[0])
    return np.array(sections)


class SignalFigures:
    """Streaming rms, peak, crest factor, VDV and MTVV of one signal sampled at fs_hz."""

    def __init__(self, fs_hz: float, mtvv_window_s: float = 1.0):
        self.dt = 1.0 / fs_hz
        self.n = 0
        self.sum2 = 0.0
        self.sum4 = 0.0
        self.peak = 0.0
        self.mtvv = 0.0
        self._window = int(round(mtvv_window_s * fs_hz))
        self._tail = np.empty(0)   # the last window of squared samples

    def add(self, x):
        """Add a chunk of samples."""
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return
        sq = x * x
        self.n += x.size
        self.sum2 += float(sq.sum())
        self.sum4 += float((sq * sq).sum())
        self.peak = max(self.peak, float(np.abs(x).max()))
        joined = np.concatenate([self._tail, sq])
        if joined.size >= self._window:
            c = np.concatenate([[0.0], np.cumsum(joined)])
            running = (c[self._window:] - c[:-self._window]) / self._window
            self.mtvv = max(self.mtvv, float(np.sqrt(max(running.max(), 0.0))))
        self._tail = joined[-self._window:] if self._window else joined[:0]

    @property
    def rms(self) -> float:
        """Return the root mean square."""
        return float(np.sqrt(self.sum2 / self.n)) if self.n else 0.0

    @property
    def vdv(self) -> float:
        """Return the vibration dose value, (integral x^4 dt)^(1/4)."""
        return float((self.sum4 * self.dt) ** 0.25)

    @property
    def crest_factor(self) -> float:
        """Return peak over rms."""
        return self.peak / self.rms if self.rms > 0 else 0.0


class WeightedSignal:
    """
    ISO 2631-1 weighted acceleration, filtered across chunks, with its figures.

    Each section is y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2]: the
    numerator a vector sum, the recursion a unit lower-banded system (BLAS dtbsv), each carrying
    its last two inputs and outputs from one chunk to the next.
    """

    def __init__(self, kind: str, fs_hz: float):
        self.sos = weighting_sos(kind, fs_hz)
        self._past = np.zeros((len(self.sos), 2, 2))   # per section: x and y, [n-2, n-1]
        self.figures = SignalFigures(fs_hz)

    def add(self, x):
        """Filter and add a chunk."""
        y = np.asarray(x, dtype=float)
        n = len(y)
        if n == 0:
            return y
        for (b0, b1, b2, _, a1, a2), past in zip(self.sos, self._past):
            before = np.concatenate([past[0], y])
            # The two outputs before the chunk head the system (their own rows: L[1, 0] = 0), so
            # every sample is the same recursion, whatever the chunks.
            drive = np.concatenate([past[1], b0 * before[2:] + b1 * before[1:-1]
                                    + b2 * before[:-2]])
            band = np.empty((3, n + 2), order='F')
            band[1], band[2], band[1, 0] = a1, a2, 0.0
            solved = dtbsv(2, band, drive, lower=1, diag=1, overwrite_x=1)
            y, past[0], past[1] = solved[2:], before[-2:], solved[-2:]
        self.figures.add(y)
        return y


def periodic_hann(n: int) -> np.ndarray:
    """
    Return the periodic Hann window of `n` samples, as scipy.signal.get_window('hann', n).

    The same operations as scipy's (a symmetric window of n + 1 samples, its last dropped), so
    the same bits.
    """
    return (0.5 + 0.5 * np.cos(np.linspace(-np.pi, np.pi, n + 1)))[:-1]


class StreamingWelch:
    """
    Welch cross-spectral densities of several channels, accumulated segment by segment.

    `max_frequency_hz` keeps the bins up to it only (all by default): the cross-spectra cost
    channels^2 per bin and segment.
    """

    def __init__(self, n_channels: int, fs_hz: float, segment: int = 8192,
                 max_frequency_hz: float = None):
        self.fs = fs_hz
        self.segment = segment
        self.window = periodic_hann(segment)
        self.scale = 1.0 / (fs_hz * np.sum(self.window ** 2))
        frequency_hz = np.fft.rfftfreq(segment, 1.0 / fs_hz)
        self._bins = len(frequency_hz) if max_frequency_hz is None else int(
            np.count_nonzero(frequency_hz <= max_frequency_hz))
        self.frequency_hz = frequency_hz[:self._bins]
        # One-sided: every bin's power doubled but the mean's and the Nyquist frequency's.
        below_nyquist = np.arange(self._bins) < segment // 2 + segment % 2
        self._one_sided = np.where((self.frequency_hz > 0) & below_nyquist, 2.0, 1.0)
        self._buffer = np.zeros((0, n_channels))
        self._sum = np.zeros((self._bins, n_channels, n_channels), dtype=complex)
        self.segments = 0

    def add(self, x):
        """Add samples (n, channels); full half-overlapping segments are transformed."""
        self._buffer = np.vstack([self._buffer, np.asarray(x, float)])
        step = self.segment // 2
        while len(self._buffer) >= self.segment:
            seg = self._buffer[:self.segment]
            seg = (seg - seg.mean(axis=0)) * self.window[:, None]
            f = np.fft.rfft(seg, axis=0)[:self._bins]
            self._sum += f[:, :, None] * np.conj(f)[:, None, :]   # the outer products
            self.segments += 1
            self._buffer = self._buffer[step:]

    def csd(self):
        """One-sided cross-spectral density matrix per frequency (unit^2/Hz)."""
        if not self.segments:
            return np.zeros_like(self._sum)
        return self._sum * (self.scale / self.segments) * self._one_sided[:, None, None]
