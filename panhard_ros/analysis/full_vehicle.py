"""
A full vehicle at rest and in free vibration, as the seeds' tables report their truck.

`static_pose` gives where the chassis's own cg (a point of the laden body) settles and how the
body is oriented, from the design pose and from the free one (springs and tyres unloaded, as a
multibody model starts); `lateral_offset_for_roll` places payloads sideways to give a roll.
"""

from dataclasses import dataclass, replace
import math

import numpy as np

from ..physics.full_vehicle import FullVehicleModel
from ..physics.full_vehicle_parameters import FullVehicleParameters


@dataclass(frozen=True)
class StaticPose:
    """
    The chassis cg's displacement (m) and the body's roll and pitch (rad) at rest.

    The chassis is the bare body (Table 1's cg, without payloads), as seed 002's Table 3 gives
    it; `laden_transverse_m` is the laden body's cg's (its `sprung_y_m`, the node's).
    """

    transverse_m: float
    vertical_m: float
    vertical_from_free_pose_m: float
    roll_rad: float
    pitch_rad: float
    laden_transverse_m: float

    @property
    def roll_axis_below_cg_m(self) -> float:
        """Return how far below the chassis cg the body rolls: -transverse / roll (nan: none)."""
        return -self.transverse_m / self.roll_rad if self.roll_rad else math.nan


def chassis_cg_displacement(model: FullVehicleModel, q):
    """Return the chassis cg's (lateral, vertical) displacement and the roll, pitch, for q."""
    v, (xc, yc, zc) = model.vehicle, model.body.cg_m
    full = dict(zip(model.full_coordinate_names, model.full_coordinates(q)))
    pitch = full.get('sprung_pitch_rad', 0.0)
    roll = full['sprung_roll_rad']
    dy = full['sprung_y_m'] - roll * (v.body.sprung_cg_height_m - zc)
    dz = full['sprung_z_m'] + roll * (v.body.sprung_cg_lateral_offset_m - yc) - pitch * (0.0 - xc)
    return dy, dz, roll, pitch


def static_pose(vehicle: FullVehicleParameters) -> StaticPose:
    """Return the vehicle's rest pose on a level road."""
    model = FullVehicleModel(vehicle)
    q = model.static_coordinates()
    dy, dz, roll, pitch = chassis_cg_displacement(model, q)
    free = chassis_cg_displacement(model, model.settlement_from_free_pose())[1]
    laden = dict(zip(model.full_coordinate_names, model.full_coordinates(q)))['sprung_y_m']
    return StaticPose(dy, dz, free, roll, pitch, laden)


def lateral_offset_for_roll(vehicle: FullVehicleParameters, roll_rad: float) -> float:
    """
    Return the lateral place (m, + left) of every payload that rolls the body by `roll_rad`.

    The static roll is linear in the payloads' lateral place (the same loads, moved): two
    solutions give the line, the third checks it.
    """
    def roll(y):
        moved = tuple(replace(p, y_m=y) for p in vehicle.payloads)
        return static_pose(vehicle.with_payloads(vehicle.payload_names, moved)).roll_rad

    r0, r1 = roll(0.0), roll(-0.1)
    y = -0.1 * (roll_rad - r0) / (r1 - r0)
    if not np.isclose(roll(y), roll_rad, rtol=1e-9, atol=1e-12):
        raise ArithmeticError("the static roll is not linear in the payloads' place")
    return float(y)
