"""Stationary random response to a two-track road: S_y = H S_u H^H and its variance."""

import numpy as np

from .frequency_response import transfer_matrix
from ..excitation.road import RoadSpectrum
from ..physics.roll_plane import RATE_LEFT, RATE_RIGHT, ROAD_LEFT, ROAD_RIGHT, RollPlaneModel


def road_response_psd(model: RollPlaneModel, spectrum: RoadSpectrum, frequency_hz, phase_rad=None):
    """
    One-sided output PSDs (dict name -> (n_freq,), unit^2/Hz) for a random road.

    The road rates enter as j omega times the elevations, so the two-track input has one 2 x 2
    spectral matrix per frequency. `phase_rad` selects one realisation of the thesis's cross-slope
    phase.
    """
    f = np.asarray(frequency_hz, dtype=float)
    h, names = transfer_matrix(model, f)
    w = 2j * np.pi * f
    # Transfer from the two elevations, with each rate tied to its elevation.
    h_road = np.stack(
        [
            h[:, :, ROAD_LEFT] + w[:, None] * h[:, :, RATE_LEFT],
            h[:, :, ROAD_RIGHT] + w[:, None] * h[:, :, RATE_RIGHT],
        ],
        axis=-1,
    )
    s_u = spectrum.spectral_matrix(f, phase_rad)
    s_y = np.einsum('foi,fij,foj->fo', h_road, s_u, np.conj(h_road)).real
    return {name: s_y[:, i] for i, name in enumerate(names)}


def variance(psd, frequency_hz):
    """Variance as the integral of a one-sided PSD over its frequency grid (trapezoidal)."""
    return float(np.trapezoid(psd, frequency_hz))
