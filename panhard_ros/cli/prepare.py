"""
panhard-prepare: compile the nonlinear models' kernels into numba's cache ahead of a first run.

    ros2 run panhard_ros prepare [roll_plane] [full_vehicle]
    python -m panhard_ros.cli.prepare

Without it the first nonlinear run on a machine compiles its kernel first (the full vehicle's:
about 35 s on a 2-core host); after it, every process loads the kernels in about a second. A
colcon build of the package runs it (set PANHARD_ROS_PREPARE=0 to skip), as does panhard-demo.
"""

import argparse
import sys

from ..physics.kernels import kernel_named, KERNEL_NAMES, prepare


def main(argv=None):
    """Compile (or load) the kernels named, by default every one; 0."""
    ap = argparse.ArgumentParser(prog='panhard-prepare', description=__doc__.split('\n')[1])
    ap.add_argument('kernels', nargs='*', metavar='KERNEL',
                    help=f'one of {", ".join(KERNEL_NAMES)} (default: all)')
    args = ap.parse_args(argv)
    names = args.kernels or KERNEL_NAMES
    for name in names:
        if name not in KERNEL_NAMES:
            ap.error(f'kernel {name!r}: one of {", ".join(KERNEL_NAMES)}')
    prepare([kernel_named(name) for name in names], report=lambda line: print(line, flush=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
