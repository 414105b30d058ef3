"""
panhard-closed-loop: the example anti-roll controller against the passive vehicle, as a table.

    panhard-closed-loop [--config highway_bus] [--duration 20] [--model nonlinear] [--json F]

On the demo's lane change and on the rough road (scenarios lane_change and random_road), the
vehicle runs passive and with the example controller (panhard_ros.control) in the loop, as
sim_node runs it in lockstep; the table gives peak and rms sprung roll, peak |LTR|, the
ISO 2631 lateral (Wd) rms and what the actuator cost: its peak moment and its peak and mean
power. Deterministic for a seed.
"""

import argparse
import json
import sys

from ..control.closed_loop import Figures, run
from ..physics import parameters
from ..resources import vehicle_config

SCENARIOS = (('lane_change', 'lane change'), ('random_road', 'rough road'))
COLUMNS = (('peak_roll_deg', 'peak roll, deg', '.2f'), ('rms_roll_deg', 'rms roll, deg', '.2f'),
           ('peak_abs_ltr', 'peak abs(LTR)', '.3f'),
           ('iso2631_lateral_wd_rms_m_per_s2', 'ISO 2631 Wd rms, m/s^2', '.3f'),
           ('peak_moment_kn_m', 'peak moment, kN m', '.1f'),
           ('peak_power_kw', 'peak power, kW', '.2f'), ('mean_power_kw', 'mean power, kW', '.2f'))


def table(results) -> str:
    """Return the Markdown table of {(scenario label, vehicle label): Figures}."""
    lines = ['| scenario | vehicle | ' + ' | '.join(title for _, title, _ in COLUMNS) + ' |',
             '| --- | --- | ' + ' | '.join('---:' for _ in COLUMNS) + ' |']
    for (scenario, vehicle), figures in results.items():
        cells = [format(getattr(figures, name), form) for name, _, form in COLUMNS]
        lines.append(f'| {scenario} | {vehicle} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def main(argv=None) -> int:
    """Run both scenarios passive and active; print the table (exit 0)."""
    ap = argparse.ArgumentParser(prog='panhard-closed-loop', description=__doc__.split('\n')[1])
    ap.add_argument('--config', default='highway_bus.yaml', help='vehicle file or shipped name')
    ap.add_argument('--duration', type=float, default=20.0, help='seconds of each scenario')
    ap.add_argument('--model', default='nonlinear', choices=('linear', 'nonlinear'))
    ap.add_argument('--seed', type=int, default=0, help='random road seed')
    ap.add_argument('--json', help='also write the figures to this JSON file')
    args = ap.parse_args(argv)
    try:
        vehicle, _ = parameters.load(vehicle_config(args.config))
    except (FileNotFoundError, parameters.ParameterError) as exc:
        print(f'panhard-closed-loop: {exc}', file=sys.stderr)
        return 2
    results = {}
    for scenario, label in SCENARIOS:
        for active, vehicle_label in ((False, 'passive'), (True, 'active')):
            results[(label, vehicle_label)] = run(vehicle, scenario, args.duration, active,
                                                  args.model, seed=args.seed)
    print(table(results))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump([{'scenario': s, 'vehicle': v, **figures._asdict()}
                       for (s, v), figures in results.items()], f, indent=1)
    return 0


__all__ = ['Figures', 'main', 'table']

if __name__ == '__main__':
    sys.exit(main())
