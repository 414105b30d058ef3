"""
panhard-rollover: the static rollover thresholds of the shipped vehicles (nonlinear model).

    python -m panhard_ros.cli.rollover [NAME_OR_FILE ...]

For each vehicle (default: every config/ file): the lateral acceleration of first wheel lift and of
tip-over in a quasi-static ramp, the tilt-table angle of first lift, and the rigid-body bound.
"""

import argparse
import math
import sys

from ..analysis.rollover import thresholds
from ..physics.parameters import load
from ..resources import shipped, vehicle_config


def main(argv=None):
    """Print the thresholds table; 0."""
    ap = argparse.ArgumentParser(prog='panhard-rollover', description=__doc__.split('\n')[1])
    ap.add_argument('vehicles', nargs='*', help='config names or parameters files')
    args = ap.parse_args(argv)
    names = args.vehicles or shipped('config')
    print('| vehicle | first wheel lift (g) | tip-over (g) | tilt-table lift (deg) '
          '| rigid bound b/h (g, deg) |')
    print('| --- | --- | --- | --- | --- |')
    for name in names:
        params, _ = load(vehicle_config(name))
        g = params.gravity_m_per_s2
        t = thresholds(params)
        print(f'| {name} | {t.first_lift_m_per_s2 / g:.4f} | {t.tip_over_m_per_s2 / g:.4f} | '
              f'{math.degrees(t.tilt_lift_rad):.2f} | {t.rigid_bound_m_per_s2 / g:.4f}, '
              f'{math.degrees(t.rigid_tilt_rad):.2f} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
