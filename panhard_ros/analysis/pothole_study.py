"""
A full vehicle's pothole study: the seeds' matrix of loads, excitation patterns and potholes.

A study file of `kind: full_vehicle_potholes` lists full-vehicle files (`vehicles`), the seeds'
excitation patterns (`patterns`: I, III, V) and pothole cases (`potholes`: w25_60, w25_80,
w50_60, `excitation.potholes.SEED_POTHOLES`), and runs every combination: the full vehicle
(`model: linear`, the default, by its exact discretisation; or `model: nonlinear`, by the node's
integrator, its `method` dop853, the default, or rk4) from rest, the pothole under the pattern's
wheels at once, `duration_s` at 1 kHz.
Each case's row holds the peak motion of the laden body's cg from rest, its roll and pitch, each
tyre's largest and smallest force, and the frequencies of the largest peaks of the cg's lateral
and vertical displacement spectra over the free decay after the pothole.
`cases` and `run_case` are plain functions of plain data, as `analysis.study`'s, so panhard-study
ships them to Dask workers the same way.
"""

from dataclasses import dataclass
import hashlib
import itertools
import json
import math
from pathlib import Path
import time
from typing import Any, Dict, List

import numpy as np

from ..excitation.potholes import PATTERNS, seed_pothole_inputs, SEED_POTHOLES
from ..physics.full_vehicle import FullVehicleModel
from ..physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from ..physics.full_vehicle_parameters import load_full_vehicle
from ..physics.nonlinear import INTEGRATION_METHODS, NonlinearDiscretisation, RecordRunner
from ..physics.parameters import ModelOptions, ParameterError
from ..physics.stepping import ModalFilter

KIND = 'full_vehicle_potholes'
STEP_S = 1e-3
BODY_METRICS = ('cg_vertical_peak_mm', 'cg_lateral_peak_mm', 'roll_peak_deg', 'pitch_peak_deg',
                'lateral_frequency_hz', 'lateral_second_frequency_hz', 'vertical_frequency_hz',
                'vertical_second_frequency_hz')
SPECTRUM_BAND_HZ = (0.3, 25.0)


class PotholeStudyError(ValueError):
    """A pothole study file that cannot be run: says which key and why."""


@dataclass(frozen=True)
class PotholeStudy:
    """A parsed, validated pothole study: every vehicle x pattern x pothole (a grid)."""

    name: str
    vary: Dict[str, List[Any]]        # vehicle (a file), pattern, pothole
    vehicle_files: Dict[str, str]     # vehicle name -> its file
    duration_s: float
    metrics: List[str]
    description: str = ''
    source: str = ''
    design: str = 'grid'
    model: str = 'linear'              # the full vehicle's model.kind: linear or nonlinear
    method: str = 'dop853'             # the nonlinear one's fixed-step method

    def cases(self) -> List[Dict[str, Any]]:
        """Return every case: {'id', 'changes': {vehicle, pattern, pothole}, 'seed': 0, ...}."""
        out = []
        keys = list(self.vary)
        for combo in itertools.product(*(self.vary[k] for k in keys)):
            changes = dict(zip(keys, combo))
            case = {'study': self.name, 'kind': KIND, 'changes': changes, 'seed': 0,
                    'vehicle_file': self.vehicle_files[changes['vehicle']],
                    'duration_s': self.duration_s, 'metrics': self.metrics}
            if self.model != 'linear':   # (a linear case's id as before the option)
                case['model'] = self.model
            if self.method != 'dop853':  # (and a dop853 one's as before the method)
                case['method'] = self.method
            identity = json.dumps({k: v for k, v in case.items() if k != 'study'},
                                  sort_keys=True)
            case['id'] = hashlib.sha1(identity.encode()).hexdigest()[:16]
            out.append(case)
        return out

    def nominal_values(self) -> Dict[str, Any]:
        """Return each key's first value (a grid has no nominal case; plots use every case)."""
        return {key: values[0] for key, values in self.vary.items()}

    @staticmethod
    def run_case(case):
        """Return a case's row (`run_case`)."""
        return run_case(case)


def wheel_metrics(wheels) -> List[str]:
    """Return the per-tyre metrics of these wheels."""
    return [f'tyre_force_{kind}_{w}_kn' for w in wheels for kind in ('peak', 'min')]


def parse_pothole_study(data: Dict[str, Any], base_dir: Path = Path('.')) -> PotholeStudy:
    """Validate a pothole study mapping; PotholeStudyError names the key."""
    from ..resources import config_path
    known = {'name', 'description', 'source', 'kind', 'vehicles', 'patterns', 'potholes',
             'duration_s', 'model', 'method'}
    unknown = sorted(set(data) - known)
    if unknown:
        raise PotholeStudyError(f'unknown key(s) {", ".join(unknown)}; known: '
                                f'{", ".join(sorted(known))}')
    vehicles = data.get('vehicles')
    if not (isinstance(vehicles, list) and vehicles):
        raise PotholeStudyError(f'vehicles = {vehicles!r}: expected a list of full-vehicle '
                                'files or shipped names')
    files, wheels = {}, None
    for name in vehicles:
        name = str(name)
        if name.endswith(('.yaml', '.yml')):
            path = Path(name) if Path(name).is_absolute() else (base_dir / name).resolve()
        else:
            try:
                path = config_path(f'{name}.yaml')
            except FileNotFoundError as exc:
                raise PotholeStudyError(f'vehicles: {name!r}: {exc}') from None
        try:
            vehicle, _ = load_full_vehicle(path)
        except ParameterError as exc:
            raise PotholeStudyError(f'vehicles: {exc}') from None
        if wheels is not None and vehicle.wheel_names != wheels:
            raise PotholeStudyError(f'vehicles: {name!r} has the wheels {vehicle.wheel_names}, '
                                    f'the first vehicle {wheels}: one study, one set of wheels')
        wheels = vehicle.wheel_names
        files[Path(name).stem] = str(path)
    patterns = data.get('patterns', list(PATTERNS))
    bad = [p for p in patterns if p not in PATTERNS]
    if bad or not patterns:
        raise PotholeStudyError(f'patterns = {patterns!r}: each one of {", ".join(PATTERNS)}')
    potholes = data.get('potholes', list(SEED_POTHOLES))
    bad = [p for p in potholes if p not in SEED_POTHOLES]
    if bad or not potholes:
        raise PotholeStudyError(f'potholes = {potholes!r}: each one of '
                                f'{", ".join(SEED_POTHOLES)}')
    model = data.get('model', 'linear')
    try:
        ModelOptions(kind=model)
    except ParameterError as exc:
        raise PotholeStudyError(f'model: {exc}') from None
    method = data.get('method', 'dop853')
    if method not in INTEGRATION_METHODS:
        raise PotholeStudyError(f'method = {method!r}: one of {", ".join(INTEGRATION_METHODS)}')
    if method != 'dop853' and model != 'nonlinear':
        raise PotholeStudyError(f"method = {method!r}: a nonlinear model's (model: nonlinear); "
                                f'model: {model} steps exactly')
    duration = float(data.get('duration_s', 25.0))
    latest_end = max(SEED_POTHOLES[p].end_s for p in potholes)
    if not (math.isfinite(duration) and duration > latest_end + 2.0):
        raise PotholeStudyError(f'duration_s = {duration!r}: must reach past the potholes '
                                f'(they end by {latest_end} s) by 2 s or more')
    return PotholeStudy(
        name=str(data.get('name', 'potholes')),
        vary={'vehicle': list(files), 'pattern': list(patterns), 'pothole': list(potholes)},
        vehicle_files=files, duration_s=duration,
        metrics=list(BODY_METRICS) + wheel_metrics(wheels),
        description=str(data.get('description', '')), source=str(data.get('source', '')),
        model=model, method=method)


def spectral_peaks_hz(signal, step_s, band_hz=SPECTRUM_BAND_HZ, count=2):
    """
    Return the frequencies (Hz) of the `count` largest local peaks of a signal's spectrum.

    The mean is removed and the record zero-padded to 8 times its length (0.0125 Hz bins for
    10 s); peaks inside `band_hz` and of a tenth of the largest or more; nan where there are
    fewer.
    """
    x = np.asarray(signal, float) - np.mean(signal)
    n = 8 * len(x)
    magnitude = np.abs(np.fft.rfft(x * np.hanning(len(x)), n))
    freq = np.fft.rfftfreq(n, step_s)
    inside = (freq >= band_hz[0]) & (freq <= band_hz[1])
    m = np.where(inside, magnitude, 0.0)
    peaks = np.flatnonzero((m[1:-1] > m[:-2]) & (m[1:-1] >= m[2:])) + 1
    if not m.any():
        return [math.nan] * count
    peaks = peaks[m[peaks] >= 0.1 * m.max()]   # a tenth of the largest: not a window's side lobe
    top = peaks[np.argsort(m[peaks])[::-1][:count]]
    return [float(freq[i]) for i in top] + [math.nan] * (count - len(top))


BODY_OUTPUTS = ('sprung_y_m', 'sprung_z_m', 'sprung_roll_rad', 'sprung_pitch_rad')


def simulate_case(vehicle, pattern, pothole, duration_s, outputs=None, model='linear',
                  method='dop853'):
    """
    Return (time, outputs, their names, their rest values) of one case from rest.

    `model`: the linear full vehicle (its exact discretisation), or 'nonlinear' (the node's
    integrator by `method`, `physics.full_vehicle_nonlinear`).
    """
    if model == 'nonlinear':
        full = NonlinearFullVehicleModel(vehicle)
        runner = RecordRunner(NonlinearDiscretisation(full, STEP_S, 'foh', method))
    else:
        full = FullVehicleModel(vehicle)
        runner = ModalFilter(full.system.discretize(STEP_S))
    system = full.system
    names = system.output_names if outputs is None else tuple(outputs)
    t = np.arange(int(round(duration_s / STEP_S)) + 1) * STEP_S
    u = seed_pothole_inputs(vehicle, pattern, pothole, t)
    x0 = full.static_state()
    x = runner.run(x0, u)
    y = system.output(x, u, outputs=names)
    rest = system.output(x0[None, :], np.zeros((1, len(full.input_names))), outputs=names)[0]
    return t, y, names, rest


def tyre_output(wheel: str) -> str:
    """Return the output of a wheel's tyre force: `front_left` -> `front_tyre_left`."""
    axle, _, side = wheel.rpartition('_')
    return f'{axle}_tyre_{side}'


def case_metrics(vehicle, pattern, pothole, duration_s, model='linear',
                 method='dop853') -> Dict[str, float]:
    """Return one case's metrics (BODY_METRICS and the tyres'), of either model."""
    outputs = BODY_OUTPUTS + tuple(tyre_output(w) for w in vehicle.wheel_names)
    t, y, names, rest = simulate_case(vehicle, pattern, pothole, duration_s, outputs, model,
                                      method)

    def motion(name):
        i = names.index(name)
        return y[:, i] - rest[i]

    out = {'cg_vertical_peak_mm': float(np.abs(motion('sprung_z_m')).max() * 1e3),
           'cg_lateral_peak_mm': float(np.abs(motion('sprung_y_m')).max() * 1e3),
           'roll_peak_deg': float(np.degrees(np.abs(motion('sprung_roll_rad')).max())),
           'pitch_peak_deg': float(np.degrees(np.abs(motion('sprung_pitch_rad')).max()))}
    decay = t >= SEED_POTHOLES[pothole].end_s
    for axis, name in (('lateral', 'sprung_y_m'), ('vertical', 'sprung_z_m')):
        signal = motion(name)[decay]
        if np.abs(signal).max() <= 1e-12:   # no motion on this axis (a symmetric case)
            first, second = math.nan, math.nan
        else:
            first, second = spectral_peaks_hz(signal, STEP_S)
        out[f'{axis}_frequency_hz'], out[f'{axis}_second_frequency_hz'] = first, second
    for wheel in vehicle.wheel_names:
        force = y[:, names.index(tyre_output(wheel))]
        out[f'tyre_force_peak_{wheel}_kn'] = float(force.max() / 1e3)
        out[f'tyre_force_min_{wheel}_kn'] = float(force.min() / 1e3)
    return out


def run_case(case: Dict[str, Any]) -> Dict[str, Any]:
    """Compute one case's row; a failing case is a row with `status: failed` and `error`."""
    start = time.perf_counter()
    changes = case['changes']
    row = {'case_id': case['id'], 'seed': case['seed'], **changes}
    try:
        vehicle, _ = load_full_vehicle(case['vehicle_file'])
        row.update(case_metrics(vehicle, changes['pattern'], changes['pothole'],
                                case['duration_s'], case.get('model', 'linear'),
                                case.get('method', 'dop853')))
        row['status'], row['error'] = 'ok', ''
    except Exception as exc:   # noqa: B902 - a failing case is data, not a crash
        row['status'], row['error'] = 'failed', f'{type(exc).__name__}: {exc}'
    row['compute_s'] = time.perf_counter() - start
    return row
