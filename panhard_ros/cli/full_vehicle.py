"""
The seeds' three-axle truck as a full vehicle: its modes and its static poses, beside the seeds.

    python -m panhard_ros.cli.full_vehicle

Prints the tables of doc/full_vehicle.md (markdown) from the shipped configs
three_axle_truck_load_{a,b,e}.yaml; the docs' test checks that they agree.
"""

from dataclasses import replace
import math
import sys

from ..analysis import seeds
from ..analysis.full_vehicle import static_pose
from ..analysis.modal import full_vehicle_modes
from ..physics.full_vehicle import FullVehicleModel
from ..physics.full_vehicle_parameters import load_full_vehicle
from ..resources import config_path

LOADS = ('a', 'b', 'e')


def truck(load):
    """Return the truck with one of the seeds' loads (a, b or e)."""
    return load_full_vehicle(config_path(f'three_axle_truck_load_{load}.yaml'))[0]


def per_axle(vehicle):
    """Return the vehicle with Table 1 read per axle: each side half of each spring and tyre."""
    return replace(vehicle, axles=tuple(
        replace(a, spring_rate_n_per_m=a.spring_rate_n_per_m / 2,
                damping_n_s_per_m=a.damping_n_s_per_m / 2,
                tyre_vertical_stiffness_n_per_m=a.tyre_vertical_stiffness_n_per_m / 2,
                tyre_vertical_damping_n_s_per_m=a.tyre_vertical_damping_n_s_per_m / 2)
        for a in vehicle.axles))


def modes_table():
    """Return the modes of the truck under each load, markdown."""
    modes = {load: full_vehicle_modes(FullVehicleModel(truck(load))) for load in LOADS}
    lines = ['| mode | ' + ' | '.join(f'load {k.upper()}: Hz (damping ratio), motion'
                                      for k in LOADS) + ' |',
             '| --- |' + ' --- |' * len(LOADS)]
    for i in range(len(modes['a'])):
        cells = [f'{m.damped_frequency_hz:.2f} ({m.damping_ratio:.3f}), {m.dominant_motion}'
                 for m in (modes[k][i] for k in LOADS)]
        lines.append(f'| {i + 1} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def seed_frequencies_table():
    """Return the seeds' response frequencies beside the nearest mode of the model, markdown."""
    rows = [('001, lateral, excitation I', load, hz) for load, values in
            seeds.LATERAL_RESPONSE_HZ.items() for hz in values]
    rows += [('001, lateral, excitation V', load, hz) for load, values in
             seeds.LATERAL_RESPONSE_V_HZ.items() for hz in values]
    rows += [('002, vertical, excitation I', 'a', hz) for hz in seeds.VERTICAL_RESPONSE_HZ]
    lines = ['| seed, response | load | seed, Hz | nearest mode of the model, Hz | its motion |',
             '| --- | --- | --- | --- | --- |']
    cache = {}
    for what, load, hz in rows:
        modes = cache.setdefault(load, full_vehicle_modes(FullVehicleModel(truck(load))))
        near = min(modes, key=lambda m: abs(m.damped_frequency_hz - hz))
        lines.append(f'| {what} | {load.upper()} | {hz:.2f} | {near.damped_frequency_hz:.2f} | '
                     f'{near.dominant_motion} |')
    return '\n'.join(lines)


def statics_table():
    """Return the static poses of the loads beside seed 002's Tables 3 and 4, markdown."""
    lines = ['| load | roll, deg: model / Table 4 | the bare chassis cg sideways, mm: model / '
             'Table 3 | the laden body cg sideways (sprung_y_m), mm | roll axis below the '
             'chassis cg, m: model / Tables 3 and 4 | the chassis cg vertically from the free '
             'pose, mm (+ up): model / Table 3 | the chassis cg vertically from the design pose, '
             'mm | pitch, deg |',
             '| --- | --- | --- | --- | --- | --- | --- | --- |']
    poses = {load: static_pose(truck(load)) for load in LOADS}
    for load, pose in poses.items():
        x, y, z = seeds.TABLE_3_COM_MM[load]
        rx = seeds.TABLE_4_ORIENTATION_DEG[load][0]
        seed_lever = (z * 1e-3 / math.radians(rx)) if load != 'a' else math.nan
        lever = pose.roll_axis_below_cg_m
        lines.append(
            f'| {load.upper()} | {math.degrees(pose.roll_rad):.4f} / {rx:g} | '
            f'{abs(pose.transverse_m) * 1e3:.3f} / {z:g} | '
            f'{abs(pose.laden_transverse_m) * 1e3:.3f} | '
            + ('- / -' if math.isnan(lever) else f'{lever:.3f} / {seed_lever:.3f}')
            + f' | {pose.vertical_from_free_pose_m * 1e3:.1f} / {y:g} | '
            f'{pose.vertical_m * 1e3:.2f} | {math.degrees(pose.pitch_rad):.3f} |')
    ratio = poses['b'].transverse_m / poses['e'].transverse_m
    seed_ratio = seeds.TABLE_3_COM_MM['b'][2] / seeds.TABLE_3_COM_MM['e'][2]
    lines.append('')
    lines.append(f'Transverse displacement B / E: model {ratio:.3f}, seed 002 {seed_ratio:.3f}.')
    return '\n'.join(lines)


def sag_table():
    """Return load A's settlement from the free pose, Table 1 read two ways, markdown."""
    lines = ['| Table 1 read | load A: the chassis cg from the free pose, mm '
             '| seed 002, Table 3 |',
             '| --- | --- | --- |']
    for reading, vehicle in (('per wheel station (each side of each axle)', truck('a')),
                             ('per axle (half of it each side)', per_axle(truck('a')))):
        sag = static_pose(vehicle).vertical_from_free_pose_m
        lines.append(f'| {reading} | {sag * 1e3:.1f} | {seeds.TABLE_3_COM_MM["a"][1]:g} |')
    return '\n'.join(lines)


def potholes_table():
    """Return the seeds' matrix (studies/seeds_potholes.yaml's cases), computed here, markdown."""
    from ..analysis.pothole_study import case_metrics
    from ..analysis.study import load_study
    from ..resources import study_path
    study = load_study(study_path('seeds_potholes'))
    lines = ['| load | excitation | pothole | cg vertical, mm | cg lateral, mm | roll, deg | '
             'pitch, deg | lateral peaks, Hz | vertical peaks, Hz | least tyre force, kN |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']

    def peaks(m, axis):
        found = [m[f'{axis}_frequency_hz'], m[f'{axis}_second_frequency_hz']]
        return ', '.join(f'{f:.2f}' for f in found if not math.isnan(f)) or '-'
    for case in study.cases():
        c = case['changes']
        vehicle = load_full_vehicle(case['vehicle_file'])[0]
        m = case_metrics(vehicle, c['pattern'], c['pothole'], case['duration_s'])
        least = min(vehicle.wheel_names, key=lambda w: m[f'tyre_force_min_{w}_kn'])
        lines.append(
            f'| {c["vehicle"].rsplit("_", 1)[1].upper()} | {c["pattern"]} | {c["pothole"]} | '
            f'{m["cg_vertical_peak_mm"]:.1f} | {m["cg_lateral_peak_mm"]:.2f} | '
            f'{m["roll_peak_deg"]:.3f} | {m["pitch_peak_deg"]:.3f} | {peaks(m, "lateral")} | '
            f'{peaks(m, "vertical")} | {m[f"tyre_force_min_{least}_kn"]:.1f} ({least}) |')
    return '\n'.join(lines)


TABLES = {'modes': modes_table, 'seed frequencies': seed_frequencies_table,
          'statics': statics_table, 'sag': sag_table, 'potholes': potholes_table}


def main(argv=None):
    """Print every table, each under its name."""
    for name, table in TABLES.items():
        print(f'<!-- {name} -->\n{table()}\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
