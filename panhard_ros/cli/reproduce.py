"""
panhard-reproduce: regenerate the thesis's Table 4.1 and Figures 2.6-2.9 and 4.1-4.4.

Writes CSV and PNG files to --out for the given vehicle (default: the highway bus) and prints the
thesis's figures beside the ones computed here. Two files have a fixed form that other tools read:
`table_4_1.csv` (model,mode,frequency_hz,damping_ratio) and `kinetostatics.csv` (lateral_force_n,
sprung_roll_rad, rod_angle_rad, cg_y_m, cg_z_m, roll_centre_y_m, roll_centre_z_m,
roll_stiffness_nm_per_rad), REP 103 signs, z up from the axle cg.
"""

import argparse
import csv
from pathlib import Path
import sys

import numpy as np

from ..analysis import thesis
from ..analysis.frequency_response import (
    frequency_response,
    lateral_acceleration_phasor,
    road_phasor,
)
from ..analysis.modal import modes
from ..physics import parameters
from ..physics.kinetostatics import KinetostaticModel
from ..physics.roll_plane import RollPlaneModel

KINETOSTATIC_COLUMNS = (
    'lateral_force_n', 'sprung_roll_rad', 'rod_angle_rad', 'cg_y_m', 'cg_z_m', 'roll_centre_y_m',
    'roll_centre_z_m', 'roll_stiffness_nm_per_rad',
)
TABLE_COLUMNS = ('model', 'mode', 'frequency_hz', 'damping_ratio')


def kinetostatic_rows(vehicle):
    """Equilibria from -44.5 kN to +44.5 kN in 1 kN steps, as dicts of KINETOSTATIC_COLUMNS."""
    forces = np.arange(-44.5e3, 44.5e3 + 1.0, 1e3)
    states = KinetostaticModel(vehicle).sweep(forces)
    return [{c: getattr(s, c) for c in KINETOSTATIC_COLUMNS} for s in states]


def table_rows(vehicle, options):
    """Damped natural frequencies of both models, modes in ascending frequency."""
    rows = []
    for dof in (5, 9):
        model = RollPlaneModel(vehicle, parameters.ModelOptions(dof=dof, overturning_moment=options
                                                                .overturning_moment))
        for mode in modes(model):
            rows.append({'model': f'{dof}dof', 'mode': mode.dominant_motion,
                         'frequency_hz': mode.damped_frequency_hz,
                         'damping_ratio': mode.damping_ratio})
    return rows


def write_csv(path, columns, rows):
    """Write rows (dicts) with a header of `columns`."""
    with open(path, 'w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow(
                {k: (f'{v:.10g}' if isinstance(v, float) else v) for k, v in row.items()})


def _responses(vehicle, options):
    f = np.linspace(0.01, 5.0, 2000)
    out = {}
    for dof in (5, 9):
        model = RollPlaneModel(vehicle, parameters.ModelOptions(
            dof=dof, overturning_moment=options.overturning_moment))
        out[('lateral', dof)] = frequency_response(
            model, f, lateral_acceleration_phasor(
                thesis.LATERAL_ACCELERATION_G * vehicle.gravity_m_per_s2, f))
        out[('road', dof)] = frequency_response(model, f, road_phasor('out_of_phase', 0.01, f))
    return f, out


def comparison(vehicle, options, ks_rows, tab_rows, freq, resp):
    """Rows (figure, thesis, here, unit) comparing the thesis's figures with this model."""
    rows = []
    by_model = {}
    for r in tab_rows:
        by_model.setdefault(r['model'], []).append(r)
    for column, key in ((0, '9dof'), (1, '5dof')):
        for name, ref in thesis.TABLE_4_1_HZ.items():
            here = next((r['frequency_hz'] for r in by_model[key] if r['mode'] == name), np.nan)
            rows.append((f'Table 4.1 {key} {name}', ref[column], here, 'Hz'))
    ks = KinetostaticModel(vehicle)
    for case, sign in (('toward_E', vehicle.axle_end_sign), ('toward_S', -vehicle.axle_end_sign)):
        s = ks.solve(sign * thesis.KINETOSTATICS_FORCE_N)
        ref = thesis.KINETOSTATICS[case]
        mirror = -1.0 if vehicle.rod_axle_end_side == 'left' else 1.0
        rows += [
            (f'2.4 F {case}: sprung roll', ref['sprung_roll_deg'],
             mirror * np.degrees(s.sprung_roll_rad), 'deg'),
            (f'2.4 F {case}: rod angle', ref['rod_angle_deg'], np.degrees(s.rod_angle_rad), 'deg'),
            (f'2.4 F {case}: roll stiffness', ref['roll_stiffness_knm_per_rad'],
             s.roll_stiffness_nm_per_rad / 1e3, 'kN m/rad'),
            (f'2.4 F {case}: roll centre below cg', ref['roll_centre_below_cg_m'],
             s.roll_centre_below_cg_m, 'm'),
        ]
    lat = resp[('lateral', 5)]
    roll = np.degrees(np.abs(lat['sprung_roll_rad']))
    ref = thesis.HARMONIC_LATERAL
    low = freq <= 0.5
    rows += [
        ('4.3.1 static sprung roll (0.3 g)', ref['static_sprung_roll_deg'], roll[0], 'deg'),
        ('4.3.1 static sprung lateral', ref['static_sprung_lateral_m'],
         abs(lat['sprung_y_m'][0]), 'm'),
        ('4.3.1 static unsprung lateral', ref['static_unsprung_lateral_m'],
         abs(lat['unsprung_y_m'][0]), 'm'),
        ('4.3.1 peak sprung roll', ref['peak_sprung_roll_deg'], roll.max(), 'deg'),
        ('4.3.1 peak sprung roll frequency', ref['peak_sprung_roll_frequency_hz'],
         freq[np.argmax(roll)], 'Hz'),
        ('4.3.1 peak sprung lateral', ref['peak_sprung_lateral_m'],
         np.abs(lat['sprung_y_m']).max(), 'm'),
        ('4.3.1 sprung roll, 0-0.5 Hz', ref['sprung_roll_below_0_5_hz_deg'], roll[low].max(),
         'deg'),
        ('4.3.1 unsprung roll, 0-0.5 Hz', ref['unsprung_roll_below_0_5_hz_deg'],
         np.degrees(np.abs(lat['unsprung_roll_rad'][low])).max(), 'deg'),
        ('4.3.1 peak unsprung roll near 3.1 Hz', ref['peak_unsprung_roll_deg'],
         np.degrees(np.abs(lat['unsprung_roll_rad'][freq > 2])).max(), 'deg'),
    ]
    for k_s, ref_hz in thesis.ROLL_FREQUENCY_VS_SPRING_RATE_HZ.items():
        m = RollPlaneModel(vehicle.with_values(spring_rate_n_per_m=k_s), options)
        here = next(x.damped_frequency_hz for x in modes(m) if x.dominant_motion == 'sprung_roll')
        rows.append((f'4.5 roll frequency at k_s = {k_s / 1e3:g} kN/m', ref_hz, here, 'Hz'))
    return rows


def plots(out, ks_rows, freq, resp, vehicle):
    """Write the figures as PNG files; returns their paths."""
    from matplotlib.figure import Figure   # the object API: no backend chosen or switched

    k = {c: np.array([r[c] for r in ks_rows]) for c in KINETOSTATIC_COLUMNS}
    fk = k['lateral_force_n'] / 1e3
    paths = []

    def save(fig, name):
        fig.tight_layout()
        path = out / name
        fig.savefig(path, dpi=110)
        paths.append(path)

    fig = Figure(figsize=(13, 3.8))
    ax = fig.subplots(1, 3)
    ax[0].plot(fk, np.degrees(k['sprung_roll_rad']))
    ax[0].set(xlabel='lateral force F_y (kN)', ylabel='sprung roll (deg)', title='(a) sprung roll')
    ax[1].plot(fk, np.degrees(k['rod_angle_rad']))
    ax[1].set(xlabel='lateral force F_y (kN)', ylabel='rod angle (deg)', title='(b) Panhard rod')
    ax[2].plot(fk, k['roll_stiffness_nm_per_rad'] / 1e3)
    ax[2].set(xlabel='lateral force F_y (kN)', ylabel='roll stiffness (kN m/rad)',
              title='(c) roll stiffness')
    fig.suptitle('Fig. 2.6  Influence of lateral force (REP 103: F_y > 0 to the left)')
    save(fig, 'fig_2_6_roll_rod_stiffness.png')

    for number, prefix, label in ((7, 'cg', 'sprung mass cg'), (8, 'roll_centre', 'roll centre')):
        fig = Figure(figsize=(13, 3.8))
        ax = fig.subplots(1, 3)
        ax[0].plot(fk, k[f'{prefix}_y_m'])
        ax[0].set(xlabel='lateral force F_y (kN)', ylabel='y (m)', title=f'(a) {label}, lateral')
        ax[1].plot(fk, k[f'{prefix}_z_m'])
        ax[1].set(xlabel='lateral force F_y (kN)', ylabel='z above axle cg (m)',
                  title=f'(b) {label}, vertical')
        ax[2].plot(k[f'{prefix}_y_m'], k[f'{prefix}_z_m'], '.-', ms=3)
        ax[2].set(xlabel='y (m)', ylabel='z (m)', title=f'(c) {label} trajectory')
        fig.suptitle(f'Fig. 2.{number}  Influence of lateral force on {label} coordinates')
        save(fig, f'fig_2_{number}_{prefix}_coordinates.png')

    fig = Figure(figsize=(13, 3.8))
    ax = fig.subplots(1, 3)
    dy = k['roll_centre_y_m'] - k['cg_y_m']
    dz = k['cg_z_m'] - k['roll_centre_z_m']
    ax[0].plot(fk, dy)
    ax[0].set(xlabel='lateral force F_y (kN)', ylabel='y_rc - y_cg (m)', title='(a) lateral')
    ax[1].plot(fk, dz)
    ax[1].set(xlabel='lateral force F_y (kN)', ylabel='z_cg - z_rc (m)', title='(b) below cg')
    ax[2].plot(dy, dz, '.-', ms=3)
    ax[2].set(xlabel='y_rc - y_cg (m)', ylabel='z_cg - z_rc (m)', title='(c) relative trajectory')
    fig.suptitle('Fig. 2.9  Roll centre relative to the sprung mass cg')
    save(fig, 'fig_2_9_roll_centre_vs_cg.png')

    specs = (
        (1, 'lateral', 'roll', 'roll_rad', 'aroll_rad_per_s2', 'deg', 'rad/s^2',
         '0.3 g harmonic lateral acceleration'),
        (2, 'lateral', 'lateral', 'y_m', 'ay_m_per_s2', 'm', 'm/s^2',
         '0.3 g harmonic lateral acceleration'),
        (3, 'road', 'roll', 'roll_rad', 'aroll_rad_per_s2', 'deg', 'rad/s^2',
         '0.01 m out-of-phase road'),
        (4, 'road', 'lateral', 'y_m', 'ay_m_per_s2', 'm', 'm/s^2', '0.01 m out-of-phase road'),
    )
    for number, excitation, what, disp, acc, disp_unit, acc_unit, title in specs:
        fig = Figure(figsize=(11, 3.8))
        ax = fig.subplots(1, 2)
        for dof, style in ((5, '-'), (9, '--')):
            r = resp[(excitation, dof)]
            for body, colour in (('sprung', 'C0'), ('unsprung', 'C1')):
                d = np.abs(r[f'{body}_{disp}'])
                a = r[f'{body}_{acc}']
                if acc == 'ay_m_per_s2' and excitation == 'lateral':
                    # Relative to the vehicle, as the thesis plots it: without a_y itself.
                    a = a - thesis.LATERAL_ACCELERATION_G * vehicle.gravity_m_per_s2
                if disp_unit == 'deg':
                    d = np.degrees(d)
                ax[0].plot(freq, d, style, color=colour, label=f'{body}, {dof}-DOF')
                ax[1].plot(freq, np.abs(a), style, color=colour, label=f'{body}, {dof}-DOF')
        ax[0].set(xlabel='frequency (Hz)', ylabel=f'{what} displacement ({disp_unit})')
        ax[1].set(xlabel='frequency (Hz)', ylabel=f'{what} acceleration ({acc_unit})')
        ax[0].legend(fontsize=8)
        fig.suptitle(f'Fig. 4.{number}  {what.capitalize()} response, {title}')
        save(fig, f'fig_4_{number}_{what}_{excitation}.png')
    return paths


def main(argv=None):
    """Entry point of `panhard-reproduce` / `lib/panhard_ros/reproduce`."""
    parser = argparse.ArgumentParser(prog='panhard-reproduce', description=__doc__.split('\n')[1])
    parser.add_argument('--out', required=True, type=Path, help='output folder (created)')
    parser.add_argument('--params', type=Path,
                        help='vehicle parameters YAML (default: the built-in highway bus)')
    args = parser.parse_args(argv)
    try:
        vehicle, options = (parameters.load(args.params) if args.params else
                            (parameters.VehicleParameters(), parameters.ModelOptions()))
    except parameters.ParameterError as exc:
        print(f'panhard-reproduce: {exc}', file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    ks_rows = kinetostatic_rows(vehicle)
    write_csv(args.out / 'kinetostatics.csv', KINETOSTATIC_COLUMNS, ks_rows)
    tab_rows = table_rows(vehicle, options)
    write_csv(args.out / 'table_4_1.csv', TABLE_COLUMNS, tab_rows)
    freq, resp = _responses(vehicle, options)
    fr_rows = []
    for i, f in enumerate(freq):
        row = {'frequency_hz': f}
        for (excitation, dof), r in resp.items():
            for key in ('sprung_roll_rad', 'unsprung_roll_rad', 'sprung_y_m', 'unsprung_y_m'):
                row[f'{excitation}_{dof}dof_{key}_amplitude'] = float(np.abs(r[key][i]))
        fr_rows.append(row)
    write_csv(args.out / 'frequency_response.csv', list(fr_rows[0]), fr_rows)
    paths = plots(args.out, ks_rows, freq, resp, vehicle)
    rows = comparison(vehicle, options, ks_rows, tab_rows, freq, resp)
    write_csv(args.out / 'comparison.csv', ('figure', 'thesis', 'here', 'unit'),
              [dict(zip(('figure', 'thesis', 'here', 'unit'), r)) for r in rows])
    if vehicle != parameters.VehicleParameters():
        print('note: the thesis figures are for the built-in highway bus; this vehicle differs.')
    width = max(len(r[0]) for r in rows)
    print(f'{"figure":<{width}}  {"thesis":>9}  {"here":>9}  {"diff":>7}  unit')
    for name, ref, here, unit in rows:
        diff = 100.0 * (here - ref) / abs(ref) if ref else float('nan')
        print(f'{name:<{width}}  {ref:9.4g}  {here:9.4g}  {diff:+6.1f}%  {unit}')
    print(f'\nwrote {len(paths) + 4} files to {args.out}: table_4_1.csv, kinetostatics.csv, '
          f'frequency_response.csv, comparison.csv and {len(paths)} PNG plots')
    return 0


if __name__ == '__main__':
    sys.exit(main())
