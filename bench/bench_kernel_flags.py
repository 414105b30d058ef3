"""
Benchmark the nonlinear kernel's fast-math flags: speed, and the same bits fresh and cached.

For each set of LLVM fast-math flags, a copy of `panhard_ros/physics/nonlinear_kernel.py` with that
set in place of `FASTMATH` is compiled in a fresh process on an empty numba cache of its own, which
integrates the demo's scenario (the lane change on the rough road, seed 3) on the bus with a
RecordRunner at 1 ms. One more process then loads every copy from its cache and times them in
turn, --repeat rounds (the host's speed drifts: each round runs every set once). Printed per set:
the step's cost (best of the rounds), its speed as a multiple of the copy without any flag,
whether the compiled and the cached run gave the same bits, and how far its states are from the
copy without flags (relative to the roll's range).

    .venv/bin/python bench/bench_kernel_flags.py [--duration 20] [--repeat 9] [--smoke]
"""

import argparse
import json
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
KERNEL = ROOT / 'panhard_ros' / 'physics' / 'nonlinear_kernel.py'

FLAG_SETS = {
    'none': [],
    'contract': ['contract'],
    'nnan ninf nsz': ['nnan', 'ninf', 'nsz'],
    'arcp': ['arcp'],
    'afn': ['afn'],
    'kept (all but reassoc)': ['nnan', 'ninf', 'nsz', 'arcp', 'contract', 'afn'],
    'reassoc': ['reassoc'],
    'all (fastmath=True)': ['nnan', 'ninf', 'nsz', 'arcp', 'contract', 'afn', 'reassoc'],
}

# Runs in a fresh process: the kernel copies (argv[1], a JSON list of paths) in place of the
# package's, each run `repeat` times in turn; prints each one's best time and saves its states.
CHILD = r"""
import importlib.util, json, sys, time
import numpy as np
from panhard_ros.excitation.scenarios import ExcitationSource, from_ros_names
from panhard_ros.physics import nonlinear
from panhard_ros.physics.parameters import VehicleParameters
paths, duration_s, repeat = json.loads(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
kernels = []
for i, path in enumerate(paths):
    name = 'kernel_' + path.split('/')[-2]   # the same name in every process: numba's cache
    spec = importlib.util.spec_from_file_location(name, path)
    sys.modules[name] = module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    kernels.append(module)
source = ExcitationSource(from_ros_names({'scenario': 'lane_change_rough_road', 'seed': 3}))
grid, u = source.model_inputs(duration_s, 1e-3)
model = nonlinear.NonlinearRollPlaneModel(VehicleParameters())
discrete = nonlinear.NonlinearDiscretisation(model, 1e-3, 'foh')
x0 = model.static_state(u[0])
times = [[] for _ in kernels]
states = [None] * len(kernels)
for round_ in range(repeat + 1):   # round 0 compiles or loads each copy
    for i, kernel in enumerate(kernels):
        nonlinear._kernel = lambda kernel=kernel: kernel
        runner = nonlinear.RecordRunner(discrete)
        start = time.perf_counter()
        states[i] = runner.run(x0, u)
        if round_:
            times[i].append(time.perf_counter() - start)
for i, path in enumerate(paths):
    np.save(path + '.npy', states[i])
print(json.dumps([min(t) / len(grid) * 1e6 for t in times]))
"""


def kernel_with(flags, folder):
    """Write the kernel's source with `flags` as its FASTMATH into folder; return the path."""
    source = KERNEL.read_text()
    line = f'FASTMATH = frozenset({set(flags)!r})' if flags else 'FASTMATH = frozenset()'
    source, n = re.subn(r'^FASTMATH = frozenset\(.*\)$', line, source, flags=re.M)
    if n != 1:
        raise SystemExit(f'{KERNEL}: no single FASTMATH line to replace')
    path = Path(folder) / 'nonlinear_kernel.py'
    path.write_text(source)
    return path


def run_child(paths, duration_s, repeat, cache):
    """Run CHILD on the kernel copies at `paths`, numba's cache in `cache`: (us/step, states)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get('PYTHONPATH', '')]))
    result = subprocess.run([sys.executable, '-c', CHILD, json.dumps([str(p) for p in paths]),
                             str(duration_s), str(repeat)], env=env,
                            capture_output=True, text=True)
    if result.returncode:
        raise SystemExit(f'the timing process failed:\n{result.stderr}')
    step_us = json.loads(result.stdout.strip().splitlines()[-1])
    return step_us, [np.load(f'{p}.npy') for p in paths]


def measure(sets, duration_s, repeat):
    """Compile each set fresh in a process of its own, then time them all from the cache."""
    with tempfile.TemporaryDirectory() as root:
        cache = Path(root) / 'cache'   # numba keeps each copy's entries under its own folder
        paths = []
        for i, flags in enumerate(sets.values()):
            folder = Path(root) / f'set{i}'
            folder.mkdir()
            paths.append(kernel_with(flags, folder))
        fresh = [run_child([path], duration_s, 1, cache)[1][0] for path in paths]
        step_us, cached = run_child(paths, duration_s, repeat, cache)
    return {name: {'step_us': step_us[i], 'states': cached[i],
                   'first_difference': first_difference(fresh[i], cached[i])}
            for i, name in enumerate(sets)}


def first_difference(a, b):
    """Return the first row where two state records differ (None: the same bits)."""
    rows = np.nonzero((a != b).any(axis=1))[0]
    return int(rows[0]) if len(rows) else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=20.0, help='scenario length, s')
    parser.add_argument('--repeat', type=int, default=9, help='timed rounds, the best kept')
    parser.add_argument('--smoke', action='store_true',
                        help='no flags and the kept set only, 1 s, one run (seconds, for CI)')
    args = parser.parse_args()
    sets = FLAG_SETS
    if args.smoke:
        sets = {k: v for k, v in FLAG_SETS.items() if k in ('none', 'kept (all but reassoc)')}
        args.duration, args.repeat = 1.0, 1
    results = measure(sets, args.duration, args.repeat)
    base = results['none']
    roll = 4   # the state's column of the body's roll (model.nonlinear.ROLL_S)
    span = np.ptp(base['states'][:, roll])
    print(f'nonlinear kernel, bus, {args.duration:g} s of lane_change_rough_road (seed 3) at 1 ms;'
          f' best of {args.repeat} rounds, each set once a round, from the cache')
    print(f'{"flags":<26} {"us/step":>8} {"speed":>7} {"fresh = cached":>15} '
          f'{"vs none (roll range)":>21}')
    for name, r in results.items():
        same = 'yes' if r['first_difference'] is None else f'no, row {r["first_difference"]}'
        deviation = np.abs(r['states'][:, roll] - base['states'][:, roll]).max() / span
        print(f'{name:<26} {r["step_us"]:8.2f} {base["step_us"] / r["step_us"]:6.2f}x '
              f'{same:>15} {deviation:21.1e}')


if __name__ == '__main__':
    main()
