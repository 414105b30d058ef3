"""
Benchmark the full vehicle offline: the seeds' three-axle truck against the roll plane.

The truck with load B (config/three_axle_truck_load_b.yaml, 14 coordinates) over --minutes of
the thesis's rough road at 60 km/h under its front wheels, each axle behind seeing it its
wheelbase later (`excitation.wheelbase`), with a 0.3 g lane change; integrated at 1 kHz by the
exact discretisation (`physics.stepping.ModalFilter`), the best of --repeat runs: the states
alone, and the states with the body's motion and every tyre force. Beside it in the same run the
roll-plane heavy truck (5-DOF, config/heavy_truck_offset_payload.yaml) over the same front
tracks, the baseline. Then the nonlinear forms over the first --nonlinear-minutes: the truck's
(`physics.full_vehicle_nonlinear`, the node's fixed-step integrator, `RecordRunner`) and the
roll plane's nonlinear heavy truck beside it, and a pothole study's case (the seeds' pothole,
25 s), each by both methods (`integration.method`). Speeds as multiples of real time.

    .venv/bin/python bench/bench_full_vehicle.py [--minutes 10] [--nonlinear-minutes 2]
        [--repeat 5]
"""

import argparse
import time

import numpy as np
from panhard_ros.excitation.potholes import seed_pothole_inputs
from panhard_ros.excitation.road import synthesize, thesis_road
from panhard_ros.excitation.wheelbase import wheel_inputs
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.nonlinear import INTEGRATION_METHODS, NonlinearDiscretisation
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel
from panhard_ros.physics.nonlinear import RecordRunner
from panhard_ros.physics.parameters import load
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import ModalFilter
from panhard_ros.resources import config_path

DT = 1e-3
POTHOLE_CASE_S = 25.0   # a pothole study's default duration_s
G = 9.80665
SPEED_M_PER_S = 60 / 3.6


def best(repeat, run):
    """Return the shortest wall time of `repeat` calls of run()."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--minutes', type=float, default=10.0)
    ap.add_argument('--nonlinear-minutes', type=float, default=2.0)
    ap.add_argument('--repeat', type=int, default=5)
    args = ap.parse_args()
    seconds = args.minutes * 60.0
    road = synthesize(thesis_road('rough', SPEED_M_PER_S, 2.06, seed=1), seconds, DT,
                      min_frequency_hz=0.05, max_frequency_hz=50.0)
    t = np.arange(len(road.left_m)) * DT
    lateral = 0.3 * G * np.sin(2 * np.pi * 0.3 * t)

    vehicle, _ = load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))
    full = FullVehicleModel(vehicle)
    u = wheel_inputs(vehicle, t, road.left_m, road.right_m, SPEED_M_PER_S, lateral)
    runner = ModalFilter(full.system.discretize(DT))
    x0 = full.static_state()
    outputs = ['sprung_y_m', 'sprung_z_m', 'sprung_roll_rad', 'sprung_pitch_rad'] + [
        f'{a}_tyre_{s}' for a in vehicle.axle_names for s in ('left', 'right')]

    def states_and_outputs():
        return full.system.output(runner.run(x0, u), u, outputs=outputs)

    states_s = best(args.repeat, lambda: runner.run(x0, u))
    with_outputs_s = best(args.repeat, states_and_outputs)
    roll_plane = RollPlaneModel(*load(config_path('heavy_truck_offset_payload.yaml')))
    u5 = road.inputs(lateral)
    runner5 = ModalFilter(roll_plane.system.discretize(DT))
    x05 = roll_plane.static_state()
    baseline_s = best(args.repeat, lambda: runner5.run(x05, u5))
    print(f'{seconds:.0f} s at 1 kHz, best of {args.repeat}:')
    print(f'  full vehicle ({full.n_coordinates} coordinates, {len(full.input_names)} inputs), '
          f'states: {states_s:.3f} s -> {seconds / states_s:.0f}x real time '
          f'(target >= 1000x)')
    print(f'  the same with {len(outputs)} outputs (body, tyres): {with_outputs_s:.3f} s -> '
          f'{seconds / with_outputs_s:.0f}x real time')
    print(f'  roll plane ({roll_plane.n_coordinates} coordinates), states, the baseline: '
          f'{baseline_s:.3f} s -> {seconds / baseline_s:.0f}x real time; the full vehicle '
          f'takes {states_s / baseline_s:.1f}x its time')
    for method in INTEGRATION_METHODS:
        nonlinear(args, vehicle, u, u5, outputs, method)


def nonlinear(args, vehicle, u, u5, outputs, method):
    """Time the nonlinear truck and the nonlinear roll plane by `method` over the first minutes."""
    rows = min(int(round(args.nonlinear_minutes * 60.0 / DT)) + 1, len(u))
    seconds = (rows - 1) * DT
    model = NonlinearFullVehicleModel(vehicle)
    runner = RecordRunner(NonlinearDiscretisation(model, DT, 'foh', method))
    x0 = model.static_state(u[0])
    runner.run(x0, u[:2])   # compiled (or loaded from the cache) before the clock starts
    states_s = best(args.repeat, lambda: runner.run(x0, u[:rows]))
    with_outputs_s = best(args.repeat, lambda: model.system.output(runner.run(x0, u[:rows]),
                                                                   u[:rows], outputs))
    counts = runner.counts()
    events = sum(v for name, v in counts.items() if name.startswith(('lift_offs', 'landings')))
    flat = u[:rows].copy()
    flat[:, :2 * model.n_tyres] = 0.0   # the lane change alone: no wheel leaves the road
    flat_s = best(args.repeat, lambda: runner.run(x0, flat))
    # A pothole study's case: the seeds' 50 mm pothole at 60 km/h under excitation V, load E.
    loaded = NonlinearFullVehicleModel(load_full_vehicle(
        config_path('three_axle_truck_load_e.yaml'))[0])
    pothole_runner = RecordRunner(NonlinearDiscretisation(loaded, DT, 'foh', method))
    t = np.arange(int(round(POTHOLE_CASE_S / DT)) + 1) * DT
    pothole = seed_pothole_inputs(loaded.vehicle, 'V', 'w50_60', t)
    x0_loaded = loaded.static_state(pothole[0])
    pothole_runner.run(x0_loaded, pothole[:2])
    pothole_s = best(args.repeat, lambda: pothole_runner.run(x0_loaded, pothole))
    roll_plane = NonlinearRollPlaneModel(load(config_path('heavy_truck_offset_payload.yaml'))[0])
    runner5 = RecordRunner(NonlinearDiscretisation(roll_plane, DT, 'foh', method))
    x05 = roll_plane.static_state(u5[0])
    runner5.run(x05, u5[:2])
    baseline_s = best(args.repeat, lambda: runner5.run(x05, u5[:rows]))
    print(f'nonlinear, {seconds:.0f} s at 1 kHz ({method}, switches located), best of '
          f'{args.repeat}:')
    print(f'  full vehicle ({model.n_coordinates} coordinates, {model.n_tyres} tyres), states: '
          f'{states_s:.3f} s -> {seconds / states_s:.0f}x real time (target >= 200x)')
    print(f'  ({events // args.repeat // 2} lift-offs and landings a run: the rough road lifts '
          'the wheels)')
    print(f'  the same with {len(outputs)} outputs: {with_outputs_s:.3f} s -> '
          f'{seconds / with_outputs_s:.0f}x real time')
    print(f'  a level road (the lane change alone, no lift-off): {flat_s:.3f} s -> '
          f'{seconds / flat_s:.0f}x real time')
    print(f'  a pothole study case ({POTHOLE_CASE_S:.0f} s, load E, V, w50_60): {pothole_s:.3f} s '
          f'-> {POTHOLE_CASE_S / pothole_s:.0f}x real time')
    print(f'  roll plane (5 coordinates), states, the baseline: {baseline_s:.3f} s -> '
          f'{seconds / baseline_s:.0f}x real time; the full vehicle takes '
          f'{states_s / baseline_s:.1f}x its time')


if __name__ == '__main__':
    main()
