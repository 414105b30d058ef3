"""Free vibration: natural frequencies, damping and dominant motion of each mode."""

from dataclasses import dataclass
from typing import List

import numpy as np

from ..physics.roll_plane import RollPlaneModel

MOTIONS = {
    'sprung': ('sprung_lateral', 'sprung_bounce', 'sprung_roll'),
    'unsprung': ('unsprung_lateral', 'unsprung_vertical', 'unsprung_roll'),
    'rod': ('rod_lateral', 'rod_vertical', 'rod_roll'),
}


@dataclass(frozen=True)
class Mode:
    """One vibration mode of a roll-plane model."""

    damped_frequency_hz: float
    undamped_frequency_hz: float
    damping_ratio: float
    dominant_motion: str  # body and direction with the largest kinetic energy, e.g. 'sprung_roll'
    energy_share: float  # that motion's share of the mode's kinetic energy
    shape: np.ndarray  # displacement part of the eigenvector, largest entry real and 1


def _dominant_motion(model: RollPlaneModel, shape):
    energies = {}
    for body, j in model.cg_maps.items():
        velocity = j @ shape
        m = model.masses_kg[body]
        roll_inertia = model.roll_inertias_kg_m2[body]
        for name, w, mass in zip(MOTIONS[body], velocity, (m, m, roll_inertia)):
            energies[name] = mass * abs(w) ** 2
    total = sum(energies.values())
    name = max(energies, key=energies.get)
    return name, energies[name] / total


def modes(model: RollPlaneModel) -> List[Mode]:
    """Underdamped modes in ascending damped natural frequency (overdamped roots left out)."""
    n = model.n_coordinates
    lam, vec = np.linalg.eig(model.a)
    out = []
    for value, vector in zip(lam, vec.T):
        if value.imag <= 0:
            continue
        shape = vector[:n]
        motion, share = _dominant_motion(model, shape)
        out.append(
            Mode(
                damped_frequency_hz=float(value.imag / (2 * np.pi)),
                undamped_frequency_hz=float(abs(value) / (2 * np.pi)),
                damping_ratio=float(-value.real / abs(value)),
                dominant_motion=motion,
                energy_share=float(share),
                shape=shape / shape[np.argmax(np.abs(shape))],
            )
        )
    return sorted(out, key=lambda m: m.damped_frequency_hz)
