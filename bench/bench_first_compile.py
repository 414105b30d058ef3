"""
Benchmark the nonlinear kernels' first compile: how long, what costs it, and what it buys.

Each kernel (`physics.kernels`) is compiled in a fresh process on an empty numba cache of its
own, then timed on --seconds of the thesis's rough road at 60 km/h with the 0.3 g lane change
(the full vehicle: the seeds' truck with load B, its axles behind on their wheelbase delay; the
roll plane: the heavy truck), by `integration.method` rk4, best of --repeat. Three builds in the
same run: as shipped; numba's IR inlining off (every `inline='always'` function an ordinary call,
which LLVM may still inline: a patched copy of the package); and LLVM's optimisation off
(NUMBA_OPT=0). Then one more process loads the shipped build from its cache. Printed per kernel
and build: the compile's seconds, its share of the shipped one's, and the speed as a multiple of
real time and of the shipped build's.

    .venv/bin/python bench/bench_first_compile.py [--kernels full_vehicle,roll_plane]
        [--seconds 20] [--repeat 3] [--smoke]
"""

import argparse
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys
import tempfile

ROOT = Path(__file__).resolve().parents[1]

# Run in each build's process: compile (timed), then the rough road (timed); JSON on stdout.
RUN = r"""
import json, sys, time, warnings
warnings.simplefilter('ignore')
import numpy as np
from panhard_ros.physics.kernels import kernel_named
name, seconds, repeat = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
kernel = kernel_named(name)
cached = kernel.is_cached()
compile_s = kernel.build()
from panhard_ros.excitation.road import synthesize, thesis_road
from panhard_ros.excitation.wheelbase import wheel_inputs
from panhard_ros.physics.nonlinear import NonlinearDiscretisation, RecordRunner
from panhard_ros.resources import config_path
dt, speed = 1e-3, 60 / 3.6
road = synthesize(thesis_road('rough', speed, 2.06, seed=1), seconds, dt,
                  min_frequency_hz=0.05, max_frequency_hz=50.0)
t = np.arange(len(road.left_m)) * dt
lateral = 0.3 * 9.80665 * np.sin(2 * np.pi * 0.3 * t)
if name == 'full_vehicle':
    from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
    from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
    vehicle, _ = load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))
    model = NonlinearFullVehicleModel(vehicle)
    u = wheel_inputs(vehicle, t, road.left_m, road.right_m, speed, lateral)
else:
    from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel
    from panhard_ros.physics.parameters import load
    model = NonlinearRollPlaneModel(load(config_path('heavy_truck_offset_payload.yaml'))[0])
    u = road.inputs(lateral)
runner = RecordRunner(NonlinearDiscretisation(model, dt, 'foh', 'rk4'))
x0 = model.static_state(u[0])
best = float('inf')
for _ in range(repeat):
    start = time.perf_counter()
    runner.run(x0, u)
    best = min(best, time.perf_counter() - start)
print(json.dumps({'cached': cached, 'compile_s': compile_s, 'real_time': seconds / best,
                  'source': kernel._kernel_module().__file__}))
"""


def run_build(package_root, cache, name, args, extra_env=None):
    """Run RUN for kernel `name` from `package_root` on numba cache `cache`; return its figures."""
    env = dict(os.environ, PYTHONPATH=str(package_root), NUMBA_CACHE_DIR=str(cache),
               **(extra_env or {}))
    # From package_root: `-c` puts the working directory first on the module path.
    result = subprocess.run([sys.executable, '-c', RUN, name, str(args.seconds),
                             str(args.repeat)], env=env, cwd=package_root, capture_output=True,
                            text=True, check=False)
    if result.returncode != 0:
        raise SystemExit(result.stderr[-3000:])
    return json.loads(result.stdout.strip().splitlines()[-1])


def without_ir_inlining(work) -> Path:
    """Return a copy of the package whose `_inline` functions are ordinary compiled calls."""
    copy = work / 'no_inline'
    shutil.copytree(ROOT / 'panhard_ros', copy / 'panhard_ros',
                    ignore=shutil.ignore_patterns('__pycache__'))
    kernel = copy / 'panhard_ros' / 'physics' / 'nonlinear_kernel.py'
    text = kernel.read_text()
    line = next(line for line in text.splitlines() if line.startswith('_inline = '))
    kernel.write_text(text.replace(line, '_inline = _jit'))
    return copy


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--kernels', default='full_vehicle,roll_plane')
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--smoke', action='store_true',
                    help="the roll plane as shipped only, over 0.5 s (the suite's run)")
    args = ap.parse_args()
    kernels = args.kernels.split(',')
    if args.smoke:
        kernels, args.seconds, args.repeat = ['roll_plane'], 0.5, 1
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        builds = [('as shipped', ROOT, None)]
        if not args.smoke:
            builds += [("without numba's IR inlining", without_ir_inlining(work), None),
                       ("without LLVM's optimisation (NUMBA_OPT=0)", ROOT, {'NUMBA_OPT': '0'})]
        print(f'first compile on an empty numba cache, then {args.seconds:g} s of the rough road '
              f'by rk4 (best of {args.repeat}), each in a fresh process:')
        for name in kernels:
            figures = []
            for k, (label, root, env) in enumerate(builds):
                figures.append((label, run_build(root, work / f'cache_{name}_{k}', name, args,
                                                 env)))
            loaded = run_build(ROOT, work / f'cache_{name}_0', name, args)
            shipped = figures[0][1]
            print(f'  {name}:')
            for (label, root, _), (_, f) in zip(builds, figures):
                assert f['source'].startswith(str(root)), (label, f['source'])
            for label, f in figures:
                print(f'    {label}: compile {f["compile_s"]:.1f} s '
                      f'({f["compile_s"] / shipped["compile_s"]:.2f} of as shipped), '
                      f'{f["real_time"]:.0f}x real time '
                      f'({f["real_time"] / shipped["real_time"]:.2f} of as shipped)')
            assert loaded['cached']
            print(f'    as shipped, loaded from the cache (numba imported): '
                  f'{loaded["compile_s"]:.2f} s, '
                  f'{loaded["real_time"]:.0f}x real time')


if __name__ == '__main__':
    main()
