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


# A full vehicle's coordinates (physics.full_vehicle) by what their motion is called.
_FULL_VEHICLE_MOTIONS = {'y_m': 'lateral', 'z_m': 'vertical', 'roll_rad': 'roll',
                         'pitch_rad': 'pitch'}


def full_vehicle_modes(model) -> List[Mode]:
    """
    Underdamped modes of a `physics.full_vehicle.FullVehicleModel`, by damped frequency.

    The dominant motion is the coordinate of every body (`full_coordinate_names`: the body's
    `sprung_*`, each axle's and each bogie's) with the largest share of the mode's kinetic energy,
    e.g. 'sprung_pitch', 'rear1_vertical'; the shape is in the model's own coordinates.
    """
    n = model.n_coordinates
    lam, vec = np.linalg.eig(model.a)
    mass = np.diag(model.full_mass_matrix)
    labels = []
    for name in model.full_coordinate_names:   # <body>_<axis>; the body's name may hold a _
        axis = next(a for a in _FULL_VEHICLE_MOTIONS if name.endswith(f'_{a}'))
        labels.append(f'{name[:-len(axis) - 1]}_{_FULL_VEHICLE_MOTIONS[axis]}')
    out = []
    for value, vector in zip(lam, vec.T):
        if value.imag <= 0:
            continue
        shape = vector[:n]
        energy = mass * np.abs(model.full_map @ shape) ** 2
        k = int(np.argmax(energy))
        out.append(Mode(
            damped_frequency_hz=float(value.imag / (2 * np.pi)),
            undamped_frequency_hz=float(abs(value) / (2 * np.pi)),
            damping_ratio=float(-value.real / abs(value)),
            dominant_motion=labels[k],
            energy_share=float(energy[k] / energy.sum()),
            shape=shape / shape[np.argmax(np.abs(shape))]))
    return sorted(out, key=lambda m: m.damped_frequency_hz)
