"""
Draw doc/roll_plane_view.png: the roll plane at its largest roll beside its time plots.

The nonlinear bus in 6 s of the demo's scenario (the lane change on the rough road), drawn with
the markers' geometry (model.drawing) at the instant of peak roll, beside the roll, the LTR with
its threshold and the tyre forces:

    PYTHONPATH=. .venv/bin/python doc/make_view_figure.py
"""

from pathlib import Path

import matplotlib
import numpy as np
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.physics.drawing import roll_plane_drawing
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel, run_record
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import load_transfer_ratio

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402,I100

OUT = Path(__file__).resolve().parent / 'roll_plane_view.png'
DT = 1e-3


def main():
    """Simulate, draw and save the figure."""
    model = NonlinearRollPlaneModel(VehicleParameters())
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road', duration_s=6.0))
    t, u = source.model_inputs(6.0, DT)
    states, _ = run_record(model, u, DT)
    names = model.system.output_names
    y = model.system.output(states, u, names)
    named = {name: y[:, i] for i, name in enumerate(names)}
    k = int(np.argmax(np.abs(named['sprung_roll_rad'])))
    at = {name: float(v[k]) for name, v in named.items()}
    at.update(roll_centre_y_m=np.nan, roll_centre_z_m=np.nan)
    drawing = roll_plane_drawing(model, at, u[k])
    fig = plt.figure(figsize=(12, 5))
    view = fig.add_subplot(1, 2, 1)
    for key in ('body', 'axle', 'rod', 'road'):
        view.plot(*zip(*drawing[key]), lw=2 if key != 'body' else 1.5, label=key)
    for spring in drawing['springs']:
        view.plot(*zip(*spring), 'k--', lw=1)
    view.set_aspect('equal')
    view.set_xlim(1.8, -1.8)   # looking forward along +x: left (+y) on the left
    view.set_xlabel('y (m), left to the left')
    view.set_ylabel('z (m)')
    roll_deg = np.degrees(at['sprung_roll_rad'])
    view.set_title(f'nonlinear bus at t = {t[k]:.2f} s: roll {roll_deg:.2f} deg')
    view.legend(loc='upper right', fontsize=8)
    ltr = load_transfer_ratio(named['tyre_left'], named['tyre_right'])
    for row, (series, label) in enumerate((
            ([np.degrees(named['sprung_roll_rad'])], 'sprung roll (deg)'),
            ([ltr, np.full_like(t, 0.8)], 'LTR, threshold 0.8'),
            ([named['tyre_left'] / 1e3, named['tyre_right'] / 1e3], 'tyre forces L/R (kN)'))):
        ax = fig.add_subplot(3, 2, 2 * row + 2)
        for s in series:
            ax.plot(t, s, lw=1)
        ax.axvline(t[k], color='grey', lw=0.8)
        ax.set_ylabel(label, fontsize=8)
    ax.set_xlabel('t (s)')
    fig.tight_layout()
    fig.savefig(OUT, dpi=90)
    print(f'wrote {OUT}')


if __name__ == '__main__':
    main()
