"""
Draw doc/seeds_potholes.png: the truck's lateral and vertical response to the seeds' potholes.

The three-axle truck under the seeds' loads A, B and E over the 25 mm pothole at 60 km/h under
the wheels of excitations I, III and V (seed 001's Figs. 3, 5 and 7 show the lateral ones), the
laden body's cg from rest, and the spectra of its lateral motion over the decay:

    PYTHONPATH=. .venv/bin/python doc/make_seeds_figure.py
"""

from pathlib import Path

from matplotlib.figure import Figure
import numpy as np
from panhard_ros.analysis.pothole_study import BODY_OUTPUTS, simulate_case
from panhard_ros.cli.full_vehicle import truck
from panhard_ros.excitation.potholes import SEED_POTHOLES

OUT = Path(__file__).resolve().parent / 'seeds_potholes.png'
PATTERNS = ('I', 'III', 'V')
LOADS = ('a', 'b', 'e')


def main():
    """Simulate the nine cases, draw and save the figure."""
    fig = Figure(figsize=(13, 7.5))
    axes = fig.subplots(3, len(PATTERNS))
    pothole = SEED_POTHOLES['w25_60']
    for column, pattern in enumerate(PATTERNS):
        for load in LOADS:
            t, y, names, rest = simulate_case(truck(load), pattern, 'w25_60', 25.0, BODY_OUTPUTS)
            lateral = (y[:, 0] - rest[0]) * 1e3
            vertical = (y[:, 1] - rest[1]) * 1e3
            label = f'load {load.upper()}'
            axes[0, column].plot(t, lateral, label=label, linewidth=1)
            axes[1, column].plot(t, vertical, label=label, linewidth=1)
            decay = t >= pothole.end_s
            x = lateral[decay] - lateral[decay].mean()
            spectrum = np.abs(np.fft.rfft(x * np.hanning(len(x)), 8 * len(x)))
            freq = np.fft.rfftfreq(8 * len(x), t[1] - t[0])
            keep = freq <= 10.0
            axes[2, column].plot(freq[keep], spectrum[keep], label=label, linewidth=1)
        axes[0, column].set(title=f'excitation {pattern}: lateral motion of the cg',
                            ylabel='mm', xlim=(10, 25))
        axes[1, column].set(title=f'excitation {pattern}: vertical motion of the cg',
                            ylabel='mm', xlim=(10, 25), xlabel='time (s)')
        axes[2, column].set(title=f'excitation {pattern}: lateral spectrum after the pothole',
                            xlabel='frequency (Hz)', ylabel='|FFT| (mm)')
        for ax in axes[:, column]:
            ax.grid(alpha=0.3)
    axes[0, 0].legend()
    fig.suptitle("The seeds' truck (linear full vehicle) over a 25 mm pothole at 60 km/h "
                 '(seed 002, w_25,60)')
    fig.tight_layout()
    fig.savefig(OUT, dpi=80)
    print(f'wrote {OUT}')


if __name__ == '__main__':
    main()
