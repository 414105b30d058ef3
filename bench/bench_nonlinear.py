"""
Benchmark the nonlinear model's integrator offline: accuracy, energy and speed.

For each vehicle and step (`integration.step_s`, by default the node's 1 ms), the demo's
scenario (the lane change on the rough road) on the step's grid: the fixed-step integrator (what
sim_node, the replay and a RecordRunner run) against scipy's solve_ivp (DOP853, rtol 1e-11,
restarted at every lift-off, landing and input sample), in the same run: the largest difference of
each coordinate relative to its range, the lift-offs both find and the speed of both, as multiples
of real time (the best of --repeat runs: the host's speed moves by half from second to second).
Then the undamped bus thrown off the road for 20 s, without and with the tyres' friction limit:
the energy's spread (or its largest rise, and its fall by sliding) relative to what was put in.

    .venv/bin/python bench/bench_nonlinear.py [--duration 10] [--steps-ms 1,2] [--repeat 5]
"""

import argparse
import time

import numpy as np
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.physics import parameters
from panhard_ros.physics.nonlinear import (
    COORDINATE_NAMES,
    N_COORDINATES,
    NonlinearDiscretisation,
    NonlinearRollPlaneModel,
    RecordRunner,
    ROLL_S,
)
from panhard_ros.resources import vehicle_config

DT = 1e-3


def accuracy(name, duration_s, dt=DT, repeat=5):
    """Compare the fixed step with the reference on the demo scenario; print the figures."""
    vehicle, _ = parameters.load(vehicle_config(name))
    model = NonlinearRollPlaneModel(vehicle)
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road',
                                               duration_s=duration_s))
    grid, u = source.model_inputs(duration_s, dt)
    x0 = model.static_state(u[0])
    discrete = NonlinearDiscretisation(model, dt, 'foh')
    RecordRunner(discrete).run(x0, u[:100])   # compiled (or loaded) before the clock starts
    times = []
    for _ in range(repeat):
        runner = RecordRunner(discrete)
        start = time.perf_counter()
        fixed = runner.run(x0, u)
        times.append(time.perf_counter() - start)
    fixed_s = min(times)

    def inputs(t):
        return np.array([np.interp(t, grid, u[:, i]) for i in range(u.shape[1])])
    start = time.perf_counter()
    _, reference, switches = model.simulate(x0, inputs, grid[-1], t_eval=grid,
                                            breakpoints_s=source.times(0, len(grid)))
    reference_s = time.perf_counter() - start
    peak = np.abs(reference[:, ROLL_S]).max()
    roll_error = np.abs(fixed[:, ROLL_S] - reference[:, ROLL_S]).max() / peak
    worst = max((np.abs(fixed[:, i] - reference[:, i]).max() / np.ptp(reference[:, i]), n)
                for i, n in enumerate(COORDINATE_NAMES))
    counts = runner.counts()
    print(f'{name}: {duration_s:g} s of lane_change_rough_road, peak roll '
          f'{np.degrees(peak):.3f} deg, {counts["lift_offs_left"] + counts["lift_offs_right"]}'
          f' lift-offs (reference: {sum(1 for s in switches if s[2] == 0)})')
    print(f'  fixed-step DOP853 at {dt * 1e3:g} ms: roll error {roll_error:.2e} of the peak; '
          f'worst coordinate {worst[1]} {worst[0]:.2e} of its range')
    print(f'  speed: fixed step {duration_s / fixed_s:.0f}x real time, best of {repeat} '
          f'(median {duration_s / np.median(times):.0f}x; {fixed_s / len(grid) * 1e6:.2f} '
          f'us/step); solve_ivp reference {duration_s / reference_s:.2f}x; ratio '
          f'{reference_s / fixed_s:.0f}x')
    return roll_error, duration_s / fixed_s


def energy(duration_s=20.0):
    """
    Throw the undamped bus off the road; print the energy against what was put in.

    With tyres that grip without limit (mu = 0) the energy is kept: its spread is the
    integrator's error. With the friction limit (mu = 1) the tyres slide: its largest rise from
    one state to the next is the error, its fall friction's work.
    """
    for mu in (0.0, 1.0):
        vehicle = parameters.VehicleParameters().with_values(damping_n_s_per_m=0.0,
                                                             tyre_friction_coefficient=mu)
        model = NonlinearRollPlaneModel(vehicle)
        x0 = model.static_state()
        x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_z_m')] = 1.2
        x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_roll_rad')] = 0.3
        runner = RecordRunner(NonlinearDiscretisation(model, DT, 'foh'))
        states = runner.run(x0, np.zeros((int(round(duration_s / DT)) + 1, 5)))
        e = np.array([model.energy(x) for x in states])
        excess = e[0] - model.energy(model.static_state())
        counts = runner.counts()
        kept = (f'spread {np.ptp(e) / excess:.2e}' if mu == 0.0 else
                f'largest rise {np.diff(e).max() / excess:.2e}, '
                f'fall {(e[0] - e[-1]) / excess:.2f}')
        print(f'energy, undamped bus (friction {mu:g}), axle thrown at 1.2 m/s and 0.3 rad/s for '
              f'{duration_s:g} s: {kept} of the {excess / 1e3:.1f} kJ put in, '
              f'{counts["lift_offs_left"] + counts["lift_offs_right"]} lift-offs and '
              f'{counts["landings_left"] + counts["landings_right"]} landings, '
              f'{counts["switches_unresolved"]} switches unresolved')


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='scenario length, s')
    parser.add_argument('--steps-ms', default='1', help='integration steps to run, ms')
    parser.add_argument('--repeat', type=int, default=5, help='timed runs of each, the best kept')
    parser.add_argument('--energy-duration', type=float, default=20.0,
                        help='length of the undamped energy run, s')
    args = parser.parse_args()
    for step_ms in (float(s) for s in args.steps_ms.split(',')):
        for name in ('highway_bus', 'heavy_truck'):
            accuracy(name, args.duration, step_ms * 1e-3, args.repeat)
    energy(args.energy_duration)


if __name__ == '__main__':
    main()
