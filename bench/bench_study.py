"""
Benchmark panhard-study's engine: cases per second on one and on two Dask worker processes.

A study of --cases time-domain cases (the lane change on the thesis's rough road at 110 km/h,
--duration s simulated each, spring rates spread over 350-1050 kN/m, one seed per case) runs on a
local Dask cluster of one worker process and on one of two, each with one thread, --repeats times
on each, alternately (the median is reported: a run lasts seconds, and the host is shared).
Prints, for each: the cluster's start-up time, the wall time from the first submission to the
last result, cases per second, the cases' own compute time (measured inside each case) and the
overhead per case (wall x workers minus the compute, over the cases); then the scaling ratio two
workers / one worker (target >= 1.8).

    .venv/bin/python bench/bench_study.py [--cases 48] [--duration 60] [--repeats 5]
"""

import argparse
import logging
import os
from pathlib import Path
import sys
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from panhard_ros.analysis.study import cases, parse_study, run_case  # noqa: E402


def start_cluster(workers):
    from dask.distributed import Client, LocalCluster
    start = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.WARNING)
    client = Client(cluster)
    client.run(lambda: __import__('panhard_ros.analysis.study'))   # imports done before timing
    return cluster, client, time.perf_counter() - start


def run_once(client, case_list):
    start = time.perf_counter()
    rows = client.gather(client.map(run_case, case_list, pure=False))
    wall = time.perf_counter() - start
    failed = [r for r in rows if r['status'] != 'ok']
    if failed:
        raise RuntimeError(f'{len(failed)} cases failed: {failed[0]["error"]}')
    return wall, sum(r['compute_s'] for r in rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n')[0])
    ap.add_argument('--cases', type=int, default=48)
    ap.add_argument('--duration', type=float, default=60.0)
    ap.add_argument('--repeats', type=int, default=5)
    args = ap.parse_args()
    os.environ['PYTHONPATH'] = str(ROOT)
    for name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ[name] = '1'
    rates = [350e3 + (1050e3 - 350e3) * i / (args.cases - 2) for i in range(args.cases - 1)]
    study = parse_study({
        'name': 'bench', 'vehicle': 'highway_bus',
        'vary': {'vehicle.spring_rate_n_per_m': rates},
        'scenario': {'scenario': 'lane_change_rough_road', 'road.record_s': args.duration + 2},
        'seeds': [0], 'duration_s': args.duration,
        'metrics': ['sprung_roll_frequency_hz', 'sim_sprung_roll_rms_deg', 'sim_peak_abs_ltr',
                    'sim_iso2631_wk_rms_m_per_s2']})
    case_list = cases(study)
    print(f'{len(case_list)} cases of {args.duration:g} s simulated each, on {os.cpu_count()} '
          'cores')
    import numpy as np
    clusters = {workers: start_cluster(workers) for workers in (1, 2)}
    runs = {1: [], 2: []}
    try:
        # Alternate the two, so that the host's load drifting over the run affects both alike.
        for _ in range(args.repeats):
            for workers in (1, 2):
                runs[workers].append(run_once(clusters[workers][1], case_list))
    finally:
        for cluster, client, _ in clusters.values():
            client.close()
            cluster.close()
    n = len(case_list)
    rate = {}
    for workers in (1, 2):
        walls = [w for w, _ in runs[workers]]
        wall, compute = runs[workers][int(np.argsort(walls)[len(walls) // 2])]
        rate[workers] = n / wall
        print(f'  {workers} worker(s): start-up {clusters[workers][2]:.1f} s; {wall:.2f} s for '
              f'the cases (median of {", ".join(f"{w:.2f}" for w in walls)}), '
              f'{rate[workers]:.2f} cases/s; compute {compute / n:.3f} s per case, overhead '
              f'{(wall * workers - compute) / n * 1e3:.0f} ms per case')
    pairs = [w1 / w2 for (w1, _), (w2, _) in zip(runs[1], runs[2])]
    ratio = rate[2] / rate[1]
    print(f'scaling two workers / one: {ratio:.2f}x (target >= 1.8x): '
          f'{"met" if ratio >= 1.8 else "NOT met"}; run by run: '
          f'{", ".join(f"{r:.2f}" for r in pairs)}')


if __name__ == '__main__':
    main()
