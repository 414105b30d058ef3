"""
panhard-study: run a parameter study's cases on Dask, locally or on a cluster, resumably.

    panhard-study STUDY.yaml [--out DIR] [--workers N] [--scheduler ADDRESS] [--csv]

Every case is one call of the study's `run_case` (`analysis.study`'s, or for a full vehicle's
pothole study `analysis.pothole_study`'s), shipped to a Dask worker: a local cluster of
--workers processes (default: one per core) or, with --scheduler tcp://host:8786, an existing
Dask cluster (its workers need panhard_ros installed). Each finished case is written at once to
DIR/cases/<id>.json, so an interrupted or repeated run skips the cases already done (failed ones
are run again). A failing case is reported with its parameters and does not stop the study.
At the end: DIR/results.parquet (a row per case: id, status, error, seed, every varied parameter,
the metrics, the case's compute time), DIR/results.csv with --csv, and DIR/plots/ (each metric
against each varied parameter). Exit code 0, 1 if any case failed, 2 for a bad study file.
"""

import argparse
import json
import logging
import math
import os
from pathlib import Path
import sys
import time

from ..analysis.study import load_study, quantity_label, StudyError
from ..resources import study_path


def _client(args):
    from dask.distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), f'the Dask cluster at {args.scheduler}'
    # Local workers are new processes: make them import this same panhard_ros, and keep each to
    # one BLAS thread (the cases are the parallelism).
    package_root = str(Path(__file__).resolve().parents[2])
    os.environ['PYTHONPATH'] = os.pathsep.join(
        [package_root] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p])
    for name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ.setdefault(name, '1')
    workers = args.workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.WARNING)
    return Client(cluster), f'a local Dask cluster of {workers} worker process(es)'


def _done_rows(store: Path):
    rows = {}
    for path in store.glob('*.json'):
        try:
            row = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            continue   # a file torn by a kill: that case runs again
        rows[row['case_id']] = row
    return rows


def _write_row(store: Path, row):
    tmp = store / f'.{row["case_id"]}.tmp'
    tmp.write_text(json.dumps(row, default=float))
    tmp.replace(store / f'{row["case_id"]}.json')


def _describe(case):
    changes = ', '.join(f'{k} = {v}' for k, v in case['changes'].items()) or 'nominal'
    return f'{changes}, seed {case["seed"]}'


def run(study, out: Path, args, log=print):
    """Run the study's missing cases; return (rows in case order, failed rows)."""
    store = out / 'cases'
    store.mkdir(parents=True, exist_ok=True)
    all_cases = study.cases()
    done = {k: r for k, r in _done_rows(store).items() if r.get('status') == 'ok'}
    todo = [c for c in all_cases if c['id'] not in done]
    log(f'{study.name}: {len(all_cases)} cases, {len(all_cases) - len(todo)} done before, '
        f'{len(todo)} to run')
    if todo:
        from dask.distributed import as_completed
        client, where = _client(args)
        log(f'  on {where}')
        try:
            futures = {client.submit(study.run_case, c, key=f'case-{c["id"]}', pure=False): c
                       for c in todo}
            start, last_print, finished, failed = time.monotonic(), 0.0, 0, 0
            for future in as_completed(futures):
                case = futures[future]
                try:
                    row = future.result()
                except Exception as exc:   # noqa: B902 - a worker lost is a failed case
                    row = {'case_id': case['id'], 'seed': case['seed'], **case['changes'],
                           'status': 'failed', 'error': f'{type(exc).__name__}: {exc}',
                           'compute_s': math.nan}
                _write_row(store, row)
                finished += 1
                if row['status'] != 'ok':
                    failed += 1
                    log(f'  case {case["id"]} failed ({_describe(case)}): {row["error"]}')
                now = time.monotonic()
                if now - last_print >= 2.0 or finished == len(todo):
                    last_print = now
                    rate = finished / max(now - start, 1e-9)
                    eta = (len(todo) - finished) / rate if rate > 0 else math.inf
                    log(f'  {finished}/{len(todo)} cases run ({failed} failed), '
                        f'{now - start:.1f} s, {rate:.2f} cases/s, about {eta:.0f} s left')
        finally:
            client.close()
            if not args.scheduler and client.cluster is not None:
                client.cluster.close()
    rows_by_id = _done_rows(store)
    rows = [rows_by_id[c['id']] for c in all_cases if c['id'] in rows_by_id]
    return rows, [r for r in rows if r.get('status') != 'ok']


def table(study, rows):
    """Tidy rows: every varied parameter in every row (nominal where the case leaves it)."""
    nominal = study.nominal_values()
    columns = ['case_id', 'status', 'error', 'seed', *study.vary, *study.metrics, 'compute_s']
    out = []
    for r in rows:
        full = {**nominal, **r}
        out.append({c: full.get(c, math.nan if c in study.metrics else None) for c in columns})
    return columns, out


def write_tables(out: Path, columns, rows, csv_too):
    """Write results.parquet (and results.csv); return the paths."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    data = {c: [r[c] for r in rows] for c in columns}
    pq.write_table(pa.table(data), out / 'results.parquet')
    paths = [out / 'results.parquet']
    if csv_too:
        import csv
        with open(out / 'results.csv', 'w', newline='') as f:
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            w.writerows(rows)
        paths.append(out / 'results.csv')
    return paths


def plotted_values(study, key, rows):
    """
    Return the values of `key` a plot shows, in order, and whether they are numbers.

    Numbers ascending; names (road classes) in the study file's order, not alphabetically.
    """
    present = {r[key] for r in rows}
    numeric = all(isinstance(v, (int, float)) for v in present)
    if numeric:
        return sorted(present), True
    return [v for v in dict.fromkeys(study.vary[key]) if v in present], False


def plots(study, out: Path, rows):
    """One PNG per (metric, varied parameter): mean over seeds, with the seeds' range."""
    from matplotlib.figure import Figure   # the object API: no backend chosen or switched
    import numpy as np

    folder = out / 'plots'
    folder.mkdir(exist_ok=True)
    nominal = study.nominal_values()
    ok = [r for r in rows if r['status'] == 'ok']
    paths = []
    for key in study.vary:
        others = [k for k in study.vary if k != key]
        # One at a time: the cases with the other parameters at nominal. Grid: all cases.
        sel = ok if study.design == 'grid' else [
            r for r in ok if all(r[k] == nominal[k] for k in others)]
        xs, numeric = plotted_values(study, key, sel)
        if not xs:
            continue
        for metric in study.metrics:
            groups = [[r[metric] for r in sel if r[key] == x and r[metric] is not None
                       and not (isinstance(r[metric], float) and math.isnan(r[metric]))]
                      for x in xs]
            if not any(groups):
                continue
            pos = np.array(xs, float) if numeric else np.arange(len(xs))
            mean = np.array([np.mean(g) if g else np.nan for g in groups])
            low = np.array([np.min(g) if g else np.nan for g in groups])
            high = np.array([np.max(g) if g else np.nan for g in groups])
            fig = Figure(figsize=(5.5, 3.8))
            ax = fig.subplots()
            spread = [np.clip(mean - low, 0.0, None), np.clip(high - mean, 0.0, None)]
            ax.errorbar(pos, mean, yerr=spread, marker='o', capsize=3)
            if not numeric:
                ax.set_xticks(pos, [str(x) for x in xs])
            ax.set(xlabel=quantity_label(key), ylabel=quantity_label(metric),
                   title=f'{study.name}: {quantity_label(metric, unit=False)}')
            ax.grid(alpha=0.3)
            fig.tight_layout()
            path = folder / f'{metric}__{key}.png'
            fig.savefig(path, dpi=90)
            paths.append(path)
    return paths


def main(argv=None):
    """Entry point of `panhard-study` / `ros2 run panhard_ros study`; returns the exit code."""
    ap = argparse.ArgumentParser(prog='panhard-study', description=__doc__.strip().split('\n')[0]
                                 .split(': ', 1)[1])
    ap.add_argument('study', type=Path,
                    help='study file (YAML), or the name of a shipped one (thesis_4_5)')
    ap.add_argument('--out', type=Path, help='output folder (default: out/study/<name>)')
    ap.add_argument('--workers', type=int, default=0,
                    help='local worker processes (default: one per core)')
    ap.add_argument('--scheduler', help='address of an existing Dask scheduler, e.g. '
                                        'tcp://10.0.0.5:8786 (default: a local cluster)')
    ap.add_argument('--csv', action='store_true', help='also write results.csv')
    ap.add_argument('--no-plots', action='store_true', help='skip the plots')
    args = ap.parse_args(argv)
    if args.workers < 0:
        ap.error(f'--workers {args.workers}: must be >= 0')
    if not args.study.exists():
        try:
            args.study = study_path(str(args.study))
        except FileNotFoundError as exc:
            print(f'panhard-study: {exc}', file=sys.stderr)
            return 2
    try:
        study = load_study(args.study)
    except StudyError as exc:
        print(f'panhard-study: {exc}', file=sys.stderr)
        return 2
    out = args.out or Path('out/study') / study.name
    out.mkdir(parents=True, exist_ok=True)
    rows, failed = run(study, out, args)
    columns, tidy = table(study, rows)
    paths = write_tables(out, columns, tidy, args.csv)
    figures = [] if args.no_plots else plots(study, out, tidy)
    plotted = f' and {len(figures)} plots in {out}/plots' if figures else ''
    print(f'{len(rows) - len(failed)} cases ok, {len(failed)} failed; wrote '
          f'{", ".join(str(p) for p in paths)}{plotted}')
    for r in failed:
        changes = {k: r[k] for k in study.vary if k in r}
        print(f'  failed: case {r["case_id"]} {changes or "nominal"} seed {r["seed"]}: '
              f'{r["error"]}')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
