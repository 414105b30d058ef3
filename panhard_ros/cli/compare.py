"""
panhard-compare: the linear and the nonlinear vehicle on the same scenario, offline.

    python -m panhard_ros.cli.compare [--vehicle NAME_OR_FILE] [--scenario NAME] [--duration S]
        [--seed N] [-p NAME:=VALUE ...] [--plot FILE]

Builds the scenario's inputs as sim_node takes them (1 ms steps), runs the linear 5-DOF model (with
the overturning term) and the nonlinear model from rest, and prints their figures side by side:
peak roll, peak |LTR|, the smallest tyre force, the time with a wheel off the road and the
lift-offs. The default is seed 002's case: the offset-payload truck over a 50 mm deep, 0.5 m long
pothole under its left track at 60 km/h.
"""

import argparse
import sys

import yaml

from ..analysis.compare import simulate_both, table
from ..excitation.scenarios import ExcitationSource, from_ros_names, SCENARIOS
from ..physics.parameters import load, ParameterError
from ..resources import vehicle_config

STEP_S = 0.001
SEED_002 = ('pothole.depth_m:=0.05', 'pothole.length_m:=0.5')


def main(argv=None):
    """Print the comparison table (and write a plot); 0, or 2 on bad arguments."""
    ap = argparse.ArgumentParser(prog='panhard-compare', description=__doc__.split('\n')[1])
    ap.add_argument('--vehicle', default='heavy_truck_offset_payload')
    ap.add_argument('--scenario', default='pothole', choices=list(SCENARIOS))
    ap.add_argument('--duration', type=float, default=4.0, help='s')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('-p', dest='settings', action='append', default=None,
                    metavar='NAME:=VALUE',
                    help='a scenario setting (repeatable; default with the pothole: '
                         f'{" ".join(SEED_002)})')
    ap.add_argument('--plot', help='write the roll, LTR and tyre forces of both to this PNG')
    args = ap.parse_args(argv)
    given = args.settings if args.settings is not None else (
        list(SEED_002) if args.scenario == 'pothole' else [])
    try:
        values = {'scenario': args.scenario, 'duration_s': args.duration, 'seed': args.seed}
        for item in given:
            name, sep, value = item.partition(':=')
            if not sep:
                raise ParameterError(f'-p {item}: expected NAME:=VALUE')
            values[name] = yaml.safe_load(value)
        settings = from_ros_names(values)
        vehicle, _ = load(vehicle_config(args.vehicle))
    except (ParameterError, FileNotFoundError) as exc:
        print(f'panhard-compare: {exc}', file=sys.stderr)
        return 2
    grid, u = ExcitationSource(settings).model_inputs(args.duration, STEP_S)
    runs = simulate_both(vehicle, grid, u, STEP_S)
    print(f'{args.vehicle}, {args.scenario} ({" ".join(given) or "defaults"}), '
          f'{args.duration:g} s from rest, 1 ms steps:\n')
    print(table(runs['linear']['figures'], runs['nonlinear']['figures']))
    if args.plot:
        plot(grid, runs, args.plot, f'{args.vehicle}, {args.scenario}')
        print(f'\nwrote {args.plot}')
    return 0


def plot(time_s, runs, path, title):
    """Plot roll, LTR and tyre forces of both runs (dicts of SIGNALS) into a PNG."""
    from matplotlib.figure import Figure   # the object API: no backend chosen or switched
    import numpy as np

    from ..physics.roll_plane import load_transfer_ratio

    fig = Figure(figsize=(9, 7.5))
    axes = fig.subplots(3, 1, sharex=True)
    styles = {'linear': {'color': 'tab:blue', 'lw': 1.0},
              'nonlinear': {'color': 'tab:red', 'lw': 1.0}}
    for kind, run in runs.items():
        t = run.get('time_s', time_s)
        axes[0].plot(t, np.degrees(run['sprung_roll_rad']), label=kind, **styles[kind])
        axes[1].plot(t, load_transfer_ratio(run['tyre_left'], run['tyre_right']), **styles[kind])
        axes[2].plot(t, run['tyre_left'] / 1e3, label=f'{kind} left', **styles[kind])
        axes[2].plot(t, run['tyre_right'] / 1e3, label=f'{kind} right', ls='--',
                     **styles[kind])
    axes[0].set_ylabel('sprung roll (deg)')
    axes[1].set_ylabel('LTR')
    axes[1].set_ylim(-1.1, 1.1)
    axes[2].set_ylabel('tyre force (kN)')
    axes[2].axhline(0.0, color='k', lw=0.5)
    axes[2].set_xlabel('time (s)')
    axes[0].legend(loc='upper right')
    axes[2].legend(loc='upper right', ncol=2, fontsize='small')
    axes[0].set_title(title)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == '__main__':
    sys.exit(main())
