"""
Print doc/full_vehicle.md's rollover table: the seeds' truck's lifts, tip-over and tilt table.

The nonlinear full vehicle (three_axle_truck, bare and with the loads A, B and E) beside the
single roll plane that lumps the same truck (heavy_truck): each axle's inner-wheel lift under a
quasi-static lateral acceleration (a left turn) and on a tilt table, the tip-over, the rigid-body
bound:

    PYTHONPATH=. .venv/bin/python doc/full_vehicle_rollover_table.py
"""

import math

from panhard_ros.analysis import rollover as roll_plane
from panhard_ros.analysis.full_vehicle_rollover import rollover
from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.parameters import load
from panhard_ros.resources import vehicle_config


def main():
    """Compute and print the table."""
    print('| vehicle | tandem lifts, g | front lifts, g | tips, g | rigid bound, g '
          '| tilt: tandem, deg | front, deg | tips, deg | rigid, deg |')
    print('|---|---|---|---|---|---|---|---|---|')
    g = 9.81
    p = load(vehicle_config('heavy_truck'))[0]
    t = roll_plane.thresholds(p)
    print(f'| heavy_truck (one roll plane) | {t.first_lift_m_per_s2 / g:.3f} (the axle) | | '
          f'{t.tip_over_m_per_s2 / g:.3f} | {t.rigid_bound_m_per_s2 / g:.3f} | '
          f'{math.degrees(t.tilt_lift_rad):.2f} (the axle) | | | '
          f'{math.degrees(t.rigid_tilt_rad):.2f} |')
    for name in ('three_axle_truck', 'three_axle_truck_load_a', 'three_axle_truck_load_b',
                 'three_axle_truck_load_e'):
        r = rollover(NonlinearFullVehicleModel(load_full_vehicle(vehicle_config(name))[0]))
        lifts, tilts = r.axle_lifts(), r.axle_lifts(tilt=True)
        print(f'| {name} | {lifts["rear1"] / g:.3f} | {lifts["front"] / g:.3f} | '
              f'{r.tip_over_m_per_s2 / g:.3f} | {r.rigid_bound_m_per_s2 / g:.3f} | '
              f'{math.degrees(tilts["rear1"]):.2f} | {math.degrees(tilts["front"]):.2f} | '
              f'{math.degrees(r.tilt_tip_rad):.2f} | {math.degrees(r.rigid_tilt_rad):.2f} |')


if __name__ == '__main__':
    main()
