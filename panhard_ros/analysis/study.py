"""
Parameter studies: a study file's cases, and the metrics of one case, with no engine attached.

A study varies vehicle parameters (`vehicle.<name>`) and scenario settings (`scenario.<ROS name>`
of excitation_node, e.g. `scenario.road.speed_m_per_s`) one at a time about the nominal case or on
a full grid, over a list of seeds, and asks for metrics of two kinds:

- frequency domain, from the model: the five low modes' damped frequencies and damping ratios;
  the peak sprung roll (and lateral displacement) over 0.1-20 Hz under a 0.3 g harmonic lateral
  acceleration and under a 10 mm harmonic out-of-phase road, the thesis's section 4.5 inputs;
  and, for a random-road scenario, the rms responses from the road spectrum, S_y = H S_u H^H;
- time domain, from the same offline simulator as panhard-replay (modal filter, exact first-order
  hold on the scenario's samples at 1 kHz): rms and peak sprung roll and accelerations, peak |LTR|,
  ISO 2631-1 weighted rms and VDV.

`cases(study)` lists the cases (each with a stable id, a hash of what defines it, so a re-run can
skip those done); `run_case(case)` computes one row. Both are plain functions of plain data, so
any engine can ship them to workers.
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
import yaml

from .frequency_response import frequency_response, lateral_acceleration_phasor, road_phasor
from .metrics import lift_off_count, LTR_WARNING_THRESHOLD, OUTPUTS, RunMetrics
from .modal import modes
from .random_response import road_response_psd, variance
from .rollover import first_lift, tilt_lift
from ..excitation.scenarios import ExcitationSource, from_ros_names, settings_schema
from ..physics.nonlinear import NonlinearRollPlaneModel, small_motion_limit
from ..physics.parameters import load as load_parameters
from ..physics.parameters import ModelOptions, ParameterError, schema, VehicleParameters
from ..physics.roll_plane import RollPlaneModel

MODES = ('sprung_roll', 'sprung_bounce', 'sprung_lateral', 'unsprung_vertical', 'unsprung_roll')
FREQUENCY_METRICS = tuple(f'{m}_frequency_hz' for m in MODES) + tuple(
    f'{m}_damping_ratio' for m in MODES) + (
    'lateral_0_3g_peak_sprung_roll_deg', 'lateral_0_3g_peak_sprung_y_m',
    'out_of_phase_10mm_peak_sprung_roll_deg',
    'random_sprung_roll_rms_deg', 'random_sprung_ay_rms_m_per_s2',
    'random_sprung_az_rms_m_per_s2')
TIME_METRICS = (
    'sim_sprung_roll_rms_deg', 'sim_sprung_roll_peak_deg', 'sim_sprung_ay_rms_m_per_s2',
    'sim_sprung_az_rms_m_per_s2', 'sim_peak_abs_ltr', 'sim_time_above_ltr_0_8_s',
    'sim_iso2631_wk_rms_m_per_s2', 'sim_iso2631_wd_rms_m_per_s2',
    'sim_iso2631_wk_vdv_m_per_s1_75', 'sim_time_wheel_off_s', 'sim_lift_offs',
    'sim_anti_roll_peak_moment_kn_m', 'sim_anti_roll_mean_power_kw')
# The vehicle's static rollover thresholds (analysis.rollover, on the nonlinear model).
STATIC_METRICS = ('rollover_first_lift_g', 'rollover_tilt_lift_deg')
METRICS = FREQUENCY_METRICS + TIME_METRICS + STATIC_METRICS
DESIGNS = ('one_at_a_time', 'grid')
STEP_S = 1e-3
VROLL_RATES = ('sprung_vroll_rate_rad_per_s', 'unsprung_vroll_rate_rad_per_s')
SETTLE_S = 2.0   # simulated before the metrics window: the start from rest is not the response


# Axis labels of the metrics: (quantity, unit).
METRIC_LABELS = {
    **{f'{m}_frequency_hz': (f'{m.replace("_", " ")} mode frequency', 'Hz') for m in MODES},
    **{f'{m}_damping_ratio': (f'{m.replace("_", " ")} mode damping ratio', '-') for m in MODES},
    'lateral_0_3g_peak_sprung_roll_deg': ('peak sprung roll, 0.3 g lateral sweep', 'deg'),
    'lateral_0_3g_peak_sprung_y_m': ('peak sprung lateral displacement, 0.3 g sweep', 'm'),
    'out_of_phase_10mm_peak_sprung_roll_deg': ('peak sprung roll, 10 mm out-of-phase road',
                                               'deg'),
    'random_sprung_roll_rms_deg': ('rms sprung roll, random road (spectral)', 'deg'),
    'random_sprung_ay_rms_m_per_s2': ('rms sprung lateral acceleration, random road', 'm/s^2'),
    'random_sprung_az_rms_m_per_s2': ('rms sprung vertical acceleration, random road', 'm/s^2'),
    'sim_sprung_roll_rms_deg': ('rms sprung roll, time simulation', 'deg'),
    # A full vehicle's pothole study (analysis.pothole_study).
    'cg_vertical_peak_mm': ("peak vertical motion of the body's cg", 'mm'),
    'cg_lateral_peak_mm': ("peak lateral motion of the body's cg", 'mm'),
    'roll_peak_deg': ('peak body roll', 'deg'),
    'pitch_peak_deg': ('peak body pitch', 'deg'),
    'lateral_frequency_hz': ("largest peak of the cg's lateral spectrum", 'Hz'),
    'lateral_second_frequency_hz': ("second peak of the cg's lateral spectrum", 'Hz'),
    'vertical_frequency_hz': ("largest peak of the cg's vertical spectrum", 'Hz'),
    'vertical_second_frequency_hz': ("second peak of the cg's vertical spectrum", 'Hz'),
    'sim_sprung_roll_peak_deg': ('peak sprung roll, time simulation', 'deg'),
    'sim_sprung_ay_rms_m_per_s2': ('rms sprung lateral acceleration, time simulation', 'm/s^2'),
    'sim_sprung_az_rms_m_per_s2': ('rms sprung vertical acceleration, time simulation',
                                   'm/s^2'),
    'sim_peak_abs_ltr': ('peak |load transfer ratio|', '-'),
    'sim_time_above_ltr_0_8_s': ('time with |LTR| > 0.8', 's'),
    'sim_iso2631_wk_rms_m_per_s2': ('ISO 2631-1 Wk-weighted vertical rms', 'm/s^2'),
    'sim_iso2631_wd_rms_m_per_s2': ('ISO 2631-1 Wd-weighted lateral rms', 'm/s^2'),
    'sim_iso2631_wk_vdv_m_per_s1_75': ('ISO 2631-1 Wk-weighted vertical VDV', 'm/s^1.75'),
    'sim_time_wheel_off_s': ('time with a wheel off the road (linear: a tyre force below zero)',
                             's'),
    'sim_lift_offs': ('wheel lift-offs, both tyres', '-'),
    'sim_anti_roll_peak_moment_kn_m': ('peak anti-roll moment, example controller', 'kN m'),
    'sim_anti_roll_mean_power_kw': ('mean anti-roll actuator power', 'kW'),
    'rollover_first_lift_g': ('static lateral acceleration of first wheel lift', 'g'),
    'rollover_tilt_lift_deg': ('tilt-table angle of first wheel lift', 'deg'),
}


def quantity_label(name: str, unit: bool = True) -> str:
    """
    Make the axis label of a metric or a varied parameter, with its unit.

    Metrics from METRIC_LABELS, vehicle parameters from their schema description, scenario
    settings from the scenario schema; anything else is shown by its name.
    """
    if name in METRIC_LABELS:
        text, shown = METRIC_LABELS[name]
    else:
        section, _, field_name = name.partition('.')
        vehicle = {row['name']: row for row in schema(VehicleParameters)}
        scenario = {row['ros_name']: row for row in settings_schema()}
        if section == 'vehicle' and field_name in vehicle:
            row = vehicle[field_name]
        elif section == 'scenario' and field_name in scenario:
            row = scenario[field_name]
        else:
            return name
        # A choice (road class) by its name; a number by its description.
        text = field_name.replace('.', ' ').replace('_', ' ') if row['choices'] else (
            row['description'].split(' (')[0])
        shown = row['unit']
    return f'{text} ({shown})' if unit and shown else text


class StudyError(ValueError):
    """A study file that cannot be run: says which key and why."""


@dataclass(frozen=True)
class Study:
    """A parsed, validated study file."""

    name: str
    vehicle_file: str
    model: Dict[str, Any]
    design: str
    vary: Dict[str, List[Any]]
    scenario: Dict[str, Any]
    seeds: List[int]
    duration_s: float
    metrics: List[str]
    description: str = ''
    source: str = ''

    def cases(self) -> List[Dict[str, Any]]:
        """Return every case (`cases`)."""
        return cases(self)

    def nominal_values(self) -> Dict[str, Any]:
        """Return the nominal value of every varied key (`nominal_values`)."""
        return nominal_values(self)

    @staticmethod
    def run_case(case):
        """Return a case's row (`run_case`)."""
        return run_case(case)


def _values(key, spec):
    if isinstance(spec, list):
        values = spec
    elif isinstance(spec, dict) and set(spec) == {'values'}:
        values = spec['values']
    elif isinstance(spec, dict) and set(spec) == {'range'}:
        r = spec['range']
        if not (isinstance(r, list) and len(r) == 3 and int(r[2]) == r[2] and r[2] >= 2):
            raise StudyError(f'vary.{key}.range = {r!r}: expected [start, stop, count >= 2]')
        values = np.linspace(float(r[0]), float(r[1]), int(r[2])).tolist()
    elif isinstance(spec, dict) and set(spec) == {'geomspace'}:
        r = spec['geomspace']
        if not (isinstance(r, list) and len(r) == 3 and r[0] > 0 and r[1] > 0 and r[2] >= 2):
            raise StudyError(f'vary.{key}.geomspace = {r!r}: expected [start > 0, stop > 0, '
                             'count >= 2]')
        values = np.geomspace(float(r[0]), float(r[1]), int(r[2])).tolist()
    else:
        raise StudyError(f'vary.{key} = {spec!r}: expected a list, {{values: [...]}}, '
                         '{range: [start, stop, count]} or {geomspace: [start, stop, count]}')
    if not values:
        raise StudyError(f'vary.{key}: no values')
    return list(values)


def parse_study(data: Dict[str, Any], base_dir: Path = Path('.')) -> Study:
    """Validate a study mapping (a YAML file's content) into a Study; StudyError names the key."""
    if not isinstance(data, dict):
        raise StudyError(f'study: expected a mapping, got {type(data).__name__}')
    known = {'name', 'description', 'source', 'vehicle', 'model', 'design', 'vary', 'scenario',
             'seeds', 'duration_s', 'metrics'}
    unknown = sorted(set(data) - known)
    if unknown:
        raise StudyError(f'unknown key(s) {", ".join(unknown)}; known: {", ".join(sorted(known))}')
    design = data.get('design', 'one_at_a_time')
    if design not in DESIGNS:
        raise StudyError(f'design = {design!r}: must be one of {", ".join(DESIGNS)}')
    vehicle_file = str(data.get('vehicle', 'highway_bus'))
    if not str(vehicle_file).endswith(('.yaml', '.yml')):
        from ..resources import config_path
        try:
            vehicle_file = str(config_path(f'{vehicle_file}.yaml'))
        except FileNotFoundError as exc:
            raise StudyError(f'vehicle = {data.get("vehicle")!r}: {exc}') from None
    elif not Path(vehicle_file).is_absolute():
        vehicle_file = str((base_dir / vehicle_file).resolve())
    vary_spec = data.get('vary') or {}
    if not isinstance(vary_spec, dict):
        raise StudyError('vary: expected a mapping of parameter name to values')
    vehicle_names = {row['name'] for row in schema(VehicleParameters)}
    vary = {}
    for key, spec in vary_spec.items():
        group, _, name = key.partition('.')
        if group == 'vehicle' and name not in vehicle_names:
            raise StudyError(f'vary.{key}: no vehicle parameter {name!r}')
        if group not in ('vehicle', 'scenario', 'control'):
            raise StudyError(f'vary.{key}: vary vehicle.<name>, scenario.<setting> or '
                             'control.active')
        vary[key] = _values(key, spec)
        if group == 'control' and (name != 'active' or not all(
                isinstance(v, bool) for v in vary[key])):
            raise StudyError(f'vary.{key} = {spec!r}: the control to vary is control.active, '
                             'with true and/or false')
    seeds = data.get('seeds', [0])
    if isinstance(seeds, dict) and set(seeds) == {'count'}:
        seeds = list(range(int(seeds['count'])))
    if not (isinstance(seeds, list) and seeds and all(isinstance(s, int) and s >= 0
                                                      for s in seeds)):
        raise StudyError(f'seeds = {seeds!r}: expected a list of integers >= 0 or {{count: n}}')
    metrics = data.get('metrics', list(FREQUENCY_METRICS))
    bad = [m for m in metrics if m not in METRICS]
    if bad:
        raise StudyError(f'metrics: unknown {", ".join(bad)}; known: {", ".join(METRICS)}')
    duration = float(data.get('duration_s', 60.0))
    if not (math.isfinite(duration) and duration > 0):
        raise StudyError(f'duration_s = {duration!r}: must be > 0')
    study = Study(
        name=str(data.get('name', 'study')), vehicle_file=vehicle_file,
        model=dict(data.get('model') or {}), design=design, vary=vary,
        scenario=dict(data.get('scenario') or {}), seeds=seeds, duration_s=duration,
        metrics=list(metrics), description=str(data.get('description', '')),
        source=str(data.get('source', '')))
    # Check the nominal case and every single value once, so that a typo fails before any work.
    for key, values in vary.items():
        for value in values:
            try:
                _build(study, {key: value}, seed=seeds[0])
            except (ParameterError, ValueError) as exc:
                if isinstance(exc, StudyError):
                    raise
                # An invalid value is a failing case, reported when it runs; a wrong kind of
                # setting is an error of the file.
                if 'unknown' in str(exc):
                    raise StudyError(f'vary.{key}: {exc}') from None
    try:
        _build(study, {}, seed=seeds[0])
    except (ParameterError, ValueError) as exc:
        raise StudyError(f'the nominal case is invalid: {exc}') from None
    return study


def load_study(path):
    """
    Read and validate a study file: a parameter Study, or a full vehicle's pothole study.

    Either has `cases()`, `run_case(case)` (a plain function of plain data) and
    `nominal_values()`; `kind: full_vehicle_potholes` is `analysis.pothole_study`'s.
    """
    from .pothole_study import KIND, parse_pothole_study, PotholeStudyError
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise StudyError(f'{path}: cannot read the study: {exc}') from None
    try:
        if isinstance(data, dict) and data.get('kind') == KIND:
            return parse_pothole_study(data, path.parent)
        return parse_study(data, path.parent)
    except (StudyError, PotholeStudyError) as exc:
        raise StudyError(f'{path}: {exc}') from None


def _needs_time_domain(metrics):
    return any(m in TIME_METRICS for m in metrics)


def cases(study: Study) -> List[Dict[str, Any]]:
    """Every case of the study: {'id', 'changes': {key: value}, 'seed', ...}, nominal first."""
    if study.design == 'grid' and study.vary:
        keys = list(study.vary)
        settings = [dict(zip(keys, combo))
                    for combo in itertools.product(*(study.vary[k] for k in keys))]
    else:
        settings = [{}] + [{key: v} for key, values in study.vary.items() for v in values]
    seeds = study.seeds if _needs_time_domain(study.metrics) else study.seeds[:1]
    nominal = nominal_values(study)
    out, seen = [], set()
    for changes in settings:
        # A value equal to the nominal one is the nominal case: one id, computed once.
        changes = {k: v for k, v in changes.items() if v != nominal[k]}
        for seed in seeds:
            case = {
                'study': study.name, 'vehicle_file': study.vehicle_file, 'model': study.model,
                'scenario': study.scenario, 'changes': changes, 'seed': seed,
                'duration_s': study.duration_s, 'metrics': study.metrics,
            }
            identity = json.dumps({k: v for k, v in case.items() if k != 'study'},
                                  sort_keys=True, default=str)
            case['id'] = hashlib.sha1(identity.encode()).hexdigest()[:16]
            if case['id'] not in seen:
                seen.add(case['id'])
                out.append(case)
    return out


def _build(case_or_study, changes, seed):
    """(model, scenario settings) of a case."""
    if isinstance(case_or_study, Study):
        vehicle_file, model_opts = case_or_study.vehicle_file, case_or_study.model
        scenario = case_or_study.scenario
    else:
        vehicle_file, model_opts = case_or_study['vehicle_file'], case_or_study['model']
        scenario = case_or_study['scenario']
    vehicle, options = load_parameters(vehicle_file)
    vehicle_changes = {k.split('.', 1)[1]: v for k, v in changes.items()
                       if k.startswith('vehicle.')}
    scenario_values = dict(scenario)
    scenario_values.update({k.split('.', 1)[1]: v for k, v in changes.items()
                            if k.startswith('scenario.')})
    scenario_values['seed'] = seed
    for name, value in vehicle_changes.items():
        if isinstance(getattr(vehicle, name), float) and isinstance(value, int):
            vehicle_changes[name] = float(value)
    vehicle = vehicle.with_values(**vehicle_changes)
    options = ModelOptions(**{**options.__dict__, **model_opts})
    settings = from_ros_names(scenario_values)
    return vehicle, options, settings


def run_case(case: Dict[str, Any]) -> Dict[str, Any]:
    """
    Compute one case's metrics: a row with the case's id, changes, seed, status and metrics.

    Never raises for a bad case: the row says `status: failed` and `error`, so a study goes on.
    """
    start = time.perf_counter()
    row = {'case_id': case['id'], 'seed': case['seed'], **case['changes']}
    try:
        vehicle, options, settings = _build(case, case['changes'], case['seed'])
        # The frequency domain is the linear model's: with model.kind nonlinear, its
        # small-motion limit (the 5-DOF model with the overturning term).
        linear = (RollPlaneModel(vehicle, options) if options.kind == 'linear'
                  else small_motion_limit(vehicle))
        source = ExcitationSource(settings)   # one road record for both kinds of metric
        row.update(_frequency_metrics(linear, source, case['metrics']))
        if _needs_time_domain(case['metrics']):
            active = bool(case['changes'].get('control.active', False))
            row.update(_time_metrics(vehicle, options, source, case['duration_s'],
                                     case['metrics'], active))
        row.update(_static_metrics(vehicle, case['metrics']))
        row['status'] = 'ok'
        row['error'] = ''
    except Exception as exc:   # noqa: B902 - a failing case is data, not a crash
        row['status'] = 'failed'
        row['error'] = f'{type(exc).__name__}: {exc}'
    row['compute_s'] = time.perf_counter() - start
    return row


def _frequency_metrics(model, source, metrics) -> Dict[str, float]:
    out = {}
    wanted = [m for m in metrics if m in FREQUENCY_METRICS]
    if not wanted:
        return out
    by_motion = {}
    for m in modes(model):
        by_motion.setdefault(m.dominant_motion, m)
    for name in MODES:
        mode = by_motion.get(name)
        if f'{name}_frequency_hz' in wanted:
            out[f'{name}_frequency_hz'] = mode.damped_frequency_hz if mode else math.nan
        if f'{name}_damping_ratio' in wanted:
            out[f'{name}_damping_ratio'] = mode.damping_ratio if mode else math.nan
    harmonic = [m for m in wanted if m.startswith(('lateral_0_3g', 'out_of_phase_10mm'))]
    if harmonic:
        f = np.linspace(0.1, 20.0, 2000)
        # The thesis's 0.3 g, with the vehicle's g (9.81 in the thesis).
        lateral = frequency_response(
            model, f, lateral_acceleration_phasor(0.3 * model.params.gravity_m_per_s2, f))
        road = frequency_response(model, f, road_phasor('out_of_phase', 0.01, f))
        values = {
            'lateral_0_3g_peak_sprung_roll_deg': math.degrees(
                np.max(np.abs(lateral['sprung_roll_rad']))),
            'lateral_0_3g_peak_sprung_y_m': float(np.max(np.abs(lateral['sprung_y_m']))),
            'out_of_phase_10mm_peak_sprung_roll_deg': math.degrees(
                np.max(np.abs(road['sprung_roll_rad']))),
        }
        out.update({m: values[m] for m in harmonic})
    random_wanted = [m for m in wanted if m.startswith('random_')]
    if random_wanted:
        if source.settings.road_kind != 'random':
            for m in random_wanted:
                out[m] = math.nan
        else:
            f = np.linspace(0.05, 30.0, 3000)
            psd = road_response_psd(model, source.spectrum, f)
            values = {
                'random_sprung_roll_rms_deg': math.degrees(
                    math.sqrt(variance(psd['sprung_roll_rad'], f))),
                'random_sprung_ay_rms_m_per_s2': math.sqrt(variance(psd['sprung_ay_m_per_s2'], f)),
                'random_sprung_az_rms_m_per_s2': math.sqrt(variance(psd['sprung_az_m_per_s2'], f)),
            }
            out.update({m: values[m] for m in random_wanted})
    return out


def _time_metrics(vehicle, options, source, duration_s, metrics,
                  active=False) -> Dict[str, float]:
    """
    Return the time-domain metrics of a simulation of `source` by the model `options` asks for.

    `active` puts the example anti-roll controller in the loop (control.closed_loop); without
    it the vehicle is passive.
    """
    from ..engine.session import build_model
    total_s = SETTLE_S + duration_s
    events = None
    if active:
        from ..control.closed_loop import simulate as closed_loop
        result = closed_loop(vehicle, source, total_s, True, options, STEP_S)
        keep = result.grid_s >= SETTLE_S
        names = OUTPUTS + VROLL_RATES
        y = {name: result.column(name)[keep] for name in names}
        moment = result.moment_n_m[keep]
    else:
        grid, u = source.model_inputs(total_s, STEP_S)
        built = build_model(vehicle, options, STEP_S, 'foh', 19.6)
        runner = built.record_runner()
        x = runner.run(built.model.static_state(u[0]), u)
        if built.nonlinear:
            events = runner.counts()
        keep = grid >= SETTLE_S
        # Only the outputs the metrics use: the full output map is eight times the work.
        names = OUTPUTS + VROLL_RATES
        values_y = built.system.output(x[keep], u[keep], names)
        y = {name: values_y[:, i] for i, name in enumerate(names)}
        moment = np.zeros(np.count_nonzero(keep))
    reduced = RunMetrics(STEP_S, LTR_WARNING_THRESHOLD)
    reduced.add_outputs(y)
    f = reduced.figures()
    values = {
        'sim_sprung_roll_rms_deg': f['sprung_roll_rms_deg'],
        'sim_sprung_roll_peak_deg': f['sprung_roll_peak_deg'],
        'sim_sprung_ay_rms_m_per_s2': f['sprung_lateral_acceleration_rms_m_per_s2'],
        'sim_sprung_az_rms_m_per_s2': f['sprung_vertical_acceleration_rms_m_per_s2'],
        'sim_peak_abs_ltr': f['peak_abs_load_transfer_ratio'],
        'sim_time_above_ltr_0_8_s': f['time_above_ltr_threshold_s'],
        'sim_anti_roll_peak_moment_kn_m': float(np.max(np.abs(moment), initial=0.0) / 1e3),
        'sim_anti_roll_mean_power_kw': float(np.mean(np.abs(
            moment * (y['sprung_vroll_rate_rad_per_s'] - y['unsprung_vroll_rate_rad_per_s'])))
            / 1e3),
        'sim_time_wheel_off_s': f['time_with_tyre_lift_off_s'],
        'sim_lift_offs': lift_off_count(f, events),
        'sim_iso2631_wk_rms_m_per_s2': f['iso2631_vertical_Wk_rms_m_per_s2'],
        'sim_iso2631_wd_rms_m_per_s2': f['iso2631_lateral_Wd_rms_m_per_s2'],
        'sim_iso2631_wk_vdv_m_per_s1_75': f['iso2631_vertical_Wk_vdv_m_per_s1_75'],
    }
    return {m: values[m] for m in metrics if m in values}


def _static_metrics(vehicle, metrics) -> Dict[str, float]:
    wanted = [m for m in metrics if m in STATIC_METRICS]
    if not wanted:
        return {}
    g = vehicle.gravity_m_per_s2
    model = NonlinearRollPlaneModel(vehicle)
    values = {'rollover_first_lift_g': lambda: first_lift(model) / g,
              'rollover_tilt_lift_deg': lambda: math.degrees(tilt_lift(vehicle))}
    return {m: values[m]() for m in wanted}


def nominal_values(study: Study) -> Dict[str, Any]:
    """Return the nominal value of every varied key (the value the base case has)."""
    vehicle, _ = load_parameters(study.vehicle_file)
    settings = from_ros_names({**study.scenario, 'seed': study.seeds[0]})
    out = {}
    for key in study.vary:
        group, name = key.split('.', 1)
        if group == 'vehicle':
            out[key] = getattr(vehicle, name)
        elif group == 'control':
            out[key] = False   # the passive vehicle
        else:
            field_name = next(f for f in settings.__dataclass_fields__
                              if f == name.replace('.', '_', 1) or f == name)
            out[key] = getattr(settings, field_name)
    return out
