"""
Steady-state harmonic response through the model's named outputs.

For an input phasor u(omega), X = (j omega I - A)^-1 (B u) and Y = C X + D u, with the output maps
of the model, so the amplitudes are those of the quantities the node publishes (positions, inertial
accelerations, forces). Road rates are the derivatives of the road phasors (j omega f).
"""

import numpy as np

from ..physics.roll_plane import (
    LATERAL_ACCELERATION,
    N_INPUTS,
    RATE_LEFT,
    RATE_RIGHT,
    ROAD_LEFT,
    ROAD_RIGHT,
    RollPlaneModel,
)


def road_phasor(kind: str, amplitude_m: float, frequency_hz):
    """
    Input phasors (n, 5) for a harmonic road of one kind and amplitude.

    Kinds: 'in_phase' (f_L = f_R), 'out_of_phase' (f_L = -f_R), 'left' or 'right' only.
    """
    signs = {
        'in_phase': (1.0, 1.0),
        'out_of_phase': (1.0, -1.0),
        'left': (1.0, 0.0),
        'right': (0.0, 1.0),
    }
    if kind not in signs:
        raise ValueError(f'road kind = {kind!r}: must be one of {", ".join(signs)}')
    w = 2j * np.pi * np.asarray(frequency_hz, dtype=float)
    u = np.zeros(w.shape + (N_INPUTS,), dtype=complex)
    left, right = signs[kind]
    u[..., ROAD_LEFT] = left * amplitude_m
    u[..., ROAD_RIGHT] = right * amplitude_m
    u[..., RATE_LEFT] = w * left * amplitude_m
    u[..., RATE_RIGHT] = w * right * amplitude_m
    return u


def lateral_acceleration_phasor(amplitude_m_per_s2: float, frequency_hz):
    """Input phasors (n, 5) for a harmonic lateral acceleration."""
    f = np.asarray(frequency_hz, dtype=float)
    u = np.zeros(f.shape + (N_INPUTS,), dtype=complex)
    u[..., LATERAL_ACCELERATION] = amplitude_m_per_s2
    return u


def transfer_matrix(model: RollPlaneModel, frequency_hz):
    """
    Output-per-input transfer functions, shape (n_freq, n_outputs, n_inputs), and the names.

    Of any linear model (a roll plane's or a full vehicle's `system`).
    """
    system = model.system
    names = list(system.output_names)
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    eye = np.eye(system.n_states)
    h = np.empty((len(f), len(names), system.b.shape[1]), dtype=complex)
    for i, fi in enumerate(f):
        x = np.linalg.solve(2j * np.pi * fi * eye - system.a, system.b)
        h[i] = system.c @ x + system.d
    return h, names


def frequency_response(model: RollPlaneModel, frequency_hz, input_phasor):
    """Complex output amplitudes (dict name -> (n_freq,)) for input phasors (n_freq, 5)."""
    h, names = transfer_matrix(model, frequency_hz)
    y = np.einsum('fok,fk->fo', h, np.asarray(input_phasor).reshape(len(h), N_INPUTS))
    return {name: y[:, i] for i, name in enumerate(names)}
