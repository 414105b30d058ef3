"""ros.robot_model: the URDF read by ROS's parser, and its kinematics against the model's."""

import math

import numpy as np
from panhard_ros.physics import parameters
from panhard_ros.physics.drawing import roll_plane_drawing
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel, run_record
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
from panhard_ros.resources import vehicle_config
from panhard_ros.ros.robot_model import JOINT_NAMES, joint_positions, urdf
import pytest
from urdf_kinematics import Kinematics, roll_of

G = 9.80665


def large_roll_run(model, n=3000, dt=1e-3):
    """Rows of named outputs of a 0.7 g step with a bump under the left wheel."""
    t = np.arange(n) * dt
    u = np.zeros((n, 5))
    u[:, 0] = np.where((t > 1.0) & (t < 1.1), 0.08 * np.sin(np.pi * (t - 1.0) / 0.1), 0.0)
    u[:, 2] = np.gradient(u[:, 0], dt)
    u[:, 4] = 0.7 * G * (t > 0.2)
    names = model.system.output_names
    if isinstance(model, NonlinearRollPlaneModel):
        states, _ = run_record(model, u, dt)
        values = model.system.output(states, u, names)
    else:
        named = outputs(model, simulate(model, u, dt, model.static_state()), u)
        values = np.column_stack([named[name] for name in names])
    return [dict(zip(names, row)) for row in values[::25]], u[::25]


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck_offset_payload'])
def test_the_urdf_parses_and_moves_every_joint_it_has(name):
    vehicle, _ = parameters.load(vehicle_config(name))
    kinematics = Kinematics(urdf(vehicle, 'road'))
    assert kinematics.root == 'road'
    # robot_state_publisher drops the transforms of a moving joint it has no value for.
    assert sorted(kinematics.moving_joints()) == sorted(JOINT_NAMES)
    links = {link.name for link in kinematics.robot.links}
    assert {'sprung_mass', 'unsprung_mass', 'panhard_rod', 'wheel_left', 'wheel_right',
            'spring_left_top', 'spring_right_bottom', 'panhard_rod_body_joint'} <= links
    masses = {link.name: link.inertial.mass for link in kinematics.robot.links if link.inertial}
    assert masses == {'sprung_mass': vehicle.sprung_mass_kg,
                      'unsprung_mass': vehicle.unsprung_mass_kg}


@pytest.mark.parametrize('kind', ['nonlinear', 'linear'])
def test_forward_kinematics_puts_each_part_where_the_model_has_it(kind):
    """Body and axle at the outputs, the rod from E to S, the springs at their ends: 1e-9."""
    vehicle = VehicleParameters()
    model = (NonlinearRollPlaneModel(vehicle) if kind == 'nonlinear'
             else RollPlaneModel(vehicle, ModelOptions(overturning_moment=True)))
    kinematics = Kinematics(urdf(vehicle))
    rows, u = large_roll_run(model)
    assert max(abs(y['sprung_roll_rad']) for y in rows) > math.radians(5)   # large roll
    for y, inputs in zip(rows, u):
        positions = dict(zip(JOINT_NAMES, joint_positions(model.geometry, y)))
        for link, prefix in (('sprung_mass', 'sprung'), ('unsprung_mass', 'unsprung')):
            pose = kinematics.pose(link, positions)
            np.testing.assert_allclose(pose[:3, 3], [0.0, y[f'{prefix}_y_m'], y[f'{prefix}_z_m']],
                                       rtol=0, atol=1e-9)
            assert roll_of(pose) == pytest.approx(y[f'{prefix}_roll_rad'], abs=1e-9)
        # The drawing's rod and springs (the same points the markers show).
        y = {**y, 'roll_centre_y_m': 0.0, 'roll_centre_z_m': 0.0}
        drawing = roll_plane_drawing(model, y, inputs)
        e, s = drawing['rod']
        rod = kinematics.pose('panhard_rod', positions)
        np.testing.assert_allclose(rod[1:3, 3], e, atol=1e-9)
        np.testing.assert_allclose(kinematics.pose('panhard_rod_body_joint', positions)[1:3, 3],
                                   s, atol=1e-9)
        # The rod's +y axis points at S; on the rigid rod S is one rod length along it.
        along = rod[1:3, 1]
        towards = np.subtract(s, e)
        assert along[0] * towards[1] - along[1] * towards[0] == pytest.approx(0.0, abs=1e-9)
        assert along @ towards > 0.0
        if kind == 'nonlinear':
            np.testing.assert_allclose(e + vehicle.rod_length_m * along, s, atol=1e-9)
        for side, (bottom, top) in zip(('left', 'right'), drawing['springs']):
            np.testing.assert_allclose(
                kinematics.pose(f'spring_{side}_bottom', positions)[1:3, 3], bottom, atol=1e-9)
            np.testing.assert_allclose(
                kinematics.pose(f'spring_{side}_top', positions)[1:3, 3], top, atol=1e-9)


def test_the_urdf_follows_the_parameters():
    narrow = VehicleParameters(half_tyre_track_m=0.9, rod_axle_half_track_m=0.3)
    kinematics = Kinematics(urdf(narrow, 'world'))
    assert kinematics.root == 'world'
    assert kinematics.parent_joint['wheel_left'].origin.xyz == pytest.approx([0, 0.9, 0])
    assert kinematics.parent_joint['panhard_rod'].origin.xyz == pytest.approx([0, -0.3, 0.1])
    rod = next(link for link in kinematics.robot.links if link.name == 'panhard_rod')
    assert rod.visual.geometry.length == pytest.approx(narrow.rod_length_m)


def test_a_full_vehicles_urdf_puts_its_body_axles_and_wheels_where_the_model_has_them():
    import numpy as np
    from panhard_ros.physics.full_vehicle import FullVehicleModel
    from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
    from panhard_ros.ros.robot_model import (
        full_vehicle_joint_names, full_vehicle_joint_positions, full_vehicle_urdf,
    )
    from panhard_ros.physics.stepping import ModalFilter
    vehicle = load_full_vehicle(vehicle_config('three_axle_truck_load_e'))[0]
    model = FullVehicleModel(vehicle)
    kinematics = Kinematics(full_vehicle_urdf(model))
    names = full_vehicle_joint_names(vehicle)
    assert sorted(kinematics.moving_joints()) == sorted(names)
    # A one-sided road: the body rolls and pitches, the axles move.
    n = 1500
    u = np.zeros((n, len(model.input_names)))
    u[:, model.input_names.index('road_front_left_m')] = 0.05 * np.sin(
        np.linspace(0, np.pi, n))
    x = ModalFilter(model.system.discretize(1e-3)).run(model.static_state(), u)
    out = model.system.output(x[::100], u[::100])
    for row in out:
        y = dict(zip(model.system.output_names, row))
        pose = kinematics.pose('sprung_mass', dict(zip(names, full_vehicle_joint_positions(
            vehicle, y))))
        xc = model.body.cg_m[0]
        assert pose[:3, 3] == pytest.approx([xc, y['sprung_y_m'], y['sprung_z_m']], abs=1e-12)
        # The attitude is Ry(pitch) Rx(roll): its body y axis and x axis.
        roll, pitch = y['sprung_roll_rad'], y['sprung_pitch_rad']
        assert pose[:3, 0] == pytest.approx([math.cos(pitch), 0.0, -math.sin(pitch)], abs=1e-12)
        assert pose[:3, 1] == pytest.approx([math.sin(pitch) * math.sin(roll), math.cos(roll),
                                             math.cos(pitch) * math.sin(roll)], abs=1e-12)
        positions = dict(zip(names, full_vehicle_joint_positions(vehicle, y)))
        for axle, a in zip(vehicle.axle_names, vehicle.axles):
            wheel = kinematics.pose(f'{axle}_wheel_left', positions)[:3, 3]
            r = y[f'{axle}_roll_rad']
            assert wheel == pytest.approx([a.x_m, y[f'{axle}_y_m'] + a.half_tyre_track_m
                                           * math.cos(r), y[f'{axle}_z_m']
                                           + a.half_tyre_track_m * math.sin(r)], abs=1e-12)
