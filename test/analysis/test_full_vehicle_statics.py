"""The seeds' truck at rest: the payloads placed for seed 002's rolls, and its poses."""

import math

from panhard_ros.analysis import seeds
from panhard_ros.analysis.full_vehicle import lateral_offset_for_roll, static_pose
from panhard_ros.cli.full_vehicle import truck
import pytest


@pytest.mark.parametrize('load', ['b', 'e'])
def test_the_shipped_payloads_sit_where_they_give_table_4s_roll(load):
    vehicle = truck(load)
    roll = math.radians(seeds.TABLE_4_ORIENTATION_DEG[load][0])
    y = lateral_offset_for_roll(vehicle, roll)
    assert all(p.y_m == pytest.approx(y, abs=5e-5) for p in vehicle.payloads)
    assert -1.25 + 0.5 <= y < 0.0   # on the right half of a 2.5 m bed, inside its edge


def test_a_centred_load_neither_rolls_nor_moves_the_cg_sideways():
    pose = static_pose(truck('a'))
    assert pose.roll_rad == 0.0 and pose.transverse_m == 0.0
    assert math.isnan(pose.roll_axis_below_cg_m)
    assert pose.vertical_from_free_pose_m < pose.vertical_m < 0.0
