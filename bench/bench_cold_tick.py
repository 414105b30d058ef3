"""
CPU time of one tick's integration (10 steps of 1 ms) against the sleep before it.

sim_node's stepping thread sleeps about 10 ms between ticks. This prints the thread CPU time of
the same `ClockedSimulation.advance_to` (the built-in bus, inputs held between 100 Hz samples)
run back to back and after sleeps of 0.1-20 ms: on a shared host the same work costs several
times more after a long sleep (caches and the vCPU's state lost to other work), which is why the
node's CPU share follows its wake rate more than its arithmetic.

    .venv/bin/python bench/bench_cold_tick.py [--ticks 400]
"""

import argparse
from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from panhard_ros.engine.clocked import ClockedSimulation  # noqa: E402
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters  # noqa: E402
from panhard_ros.physics.roll_plane import RollPlaneModel  # noqa: E402
from panhard_ros.physics.stepping import discrete_model, Stepper  # noqa: E402

SLEEPS_S = (0.0, 0.0001, 0.0005, 0.001, 0.003, 0.009, 0.02)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--ticks', type=int, default=400)
    args = parser.parse_args()
    model = RollPlaneModel(VehicleParameters(), ModelOptions())
    sim = ClockedSimulation(Stepper(discrete_model(model, 1e-3), model.static_state()), 100.0)
    clock = [100.0]

    def tick():
        clock[0] += 0.01
        sim.road.add(clock[0] - 0.005, [0.001, 0.0, 0.0, 0.0, 0.0])
        sim.lateral.add(clock[0] - 0.005, [1.0])
        sim.advance_to(clock[0] + 1e-5)

    def cpu_per_tick_us(sleep_s):
        sleep = time.sleep
        start = time.thread_time()
        for _ in range(args.ticks):
            if sleep_s:
                sleep(sleep_s)
            tick()
        spent = time.thread_time() - start
        if sleep_s:
            # Less the cost of the sleep call itself, measured alone with the same sleep.
            start = time.thread_time()
            for _ in range(args.ticks):
                sleep(sleep_s)
            spent -= time.thread_time() - start
        return spent / args.ticks * 1e6

    for _ in range(50):
        tick()
    base = cpu_per_tick_us(0.0)
    print(f'one tick (10 steps), thread CPU per tick over {args.ticks} ticks:')
    for sleep_s in SLEEPS_S:
        cost = base if sleep_s == 0.0 else cpu_per_tick_us(sleep_s)
        label = 'back to back' if sleep_s == 0.0 else f'after {sleep_s * 1e3:g} ms of sleep'
        print(f'  {label:>24}: {cost:7.1f} us  ({cost / base:4.1f} x back to back)')


if __name__ == '__main__':
    main()
