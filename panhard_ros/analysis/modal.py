"""Free vibration: natural frequencies, damping and dominant motion of each mode."""

from dataclasses import dataclass
from typing import List

import numpy as np

from ..model.roll_plane import RollPlaneModel


@dataclass(frozen=True)
class Mode:
    """One vibration mode of a roll-plane model."""

    damped_frequency_hz: float
    undamped_frequency_hz: float
    damping_ratio: float
    dominant_coordinate: str
    energy_share: float  # kinetic-energy share of the dominant coordinate
    shape: np.ndarray  # displacement part of the eigenvector, largest entry real and 1


def modes(model: RollPlaneModel) -> List[Mode]:
    """Underdamped modes in ascending damped natural frequency (overdamped roots left out)."""
    n = model.n_coordinates
    lam, vec = np.linalg.eig(model.a)
    out = []
    mass_diag = np.diag(model.mass)
    for value, vector in zip(lam, vec.T):
        if value.imag <= 0:
            continue
        shape = vector[:n]
        energy = mass_diag * np.abs(shape) ** 2
        share = energy / energy.sum()
        k = int(np.argmax(share))
        out.append(
            Mode(
                damped_frequency_hz=float(value.imag / (2 * np.pi)),
                undamped_frequency_hz=float(abs(value) / (2 * np.pi)),
                damping_ratio=float(-value.real / abs(value)),
                dominant_coordinate=model.coordinate_names[k],
                energy_share=float(share[k]),
                shape=shape / shape[np.argmax(np.abs(shape))],
            )
        )
    return sorted(out, key=lambda m: m.damped_frequency_hz)
