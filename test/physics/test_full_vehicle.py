"""The linear full vehicle: its reductions to the roll plane, closed forms and static loads."""

from dataclasses import replace
import math

import numpy as np
from panhard_ros.analysis.full_vehicle import chassis_cg_displacement
from panhard_ros.analysis.modal import full_vehicle_modes
from panhard_ros.physics.full_vehicle import FullVehicleModel, mass_properties
from panhard_ros.physics.full_vehicle_parameters import (
    FullVehicleParameters, load_full_vehicle, PayloadParameters,
)
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import full_inputs, RollPlaneModel
from panhard_ros.physics.stepping import ModalFilter
from panhard_ros.resources import config_path
import pytest

DT = 1e-3
# The roll-plane outputs and their full-vehicle names for an axle called `axle`.
PAIRS = [('sprung_y_m', 'sprung_y_m'), ('sprung_z_m', 'sprung_z_m'),
         ('sprung_roll_rad', 'sprung_roll_rad'), ('unsprung_y_m', 'axle_y_m'),
         ('unsprung_z_m', 'axle_z_m'), ('unsprung_roll_rad', 'axle_roll_rad'),
         ('sprung_ay_m_per_s2', 'sprung_ay_m_per_s2'),
         ('sprung_az_m_per_s2', 'sprung_az_m_per_s2'),
         ('spring_left', 'axle_spring_left'), ('damper_right', 'axle_damper_right'),
         ('tyre_left', 'axle_tyre_left'), ('tyre_right', 'axle_tyre_right'),
         ('tyre_lateral', 'axle_tyre_lateral'), ('panhard_rod', 'axle_panhard_rod')]


def excitation(n=4000):
    """Return a rough two-track road and a lane change: the roll-plane model's five inputs."""
    t = np.arange(n) * DT
    u = np.zeros((n, 5))
    u[:, 0] = 0.01 * np.sin(7.0 * t) + 0.004 * np.sin(23.0 * t)
    u[:, 1] = 0.006 * np.sin(11.0 * t)
    u[:, 2] = 0.07 * np.cos(7.0 * t) + 0.092 * np.cos(23.0 * t)
    u[:, 3] = 0.066 * np.cos(11.0 * t)
    u[:, 4] = 2.5 * np.sin(2.0 * t)
    return u


def full_rows(model, u5, axles):
    """Return the same two tracks under each of `axles` (no delay), the lateral acceleration."""
    u = np.zeros((len(u5), len(model.input_names)))
    for axle in axles:
        for j, pattern in enumerate(('road_{}_left_m', 'road_{}_right_m',
                                     'road_rate_{}_left_m_per_s', 'road_rate_{}_right_m_per_s')):
            u[:, model.input_names.index(pattern.format(axle))] = u5[:, j]
    u[:, model.input_names.index('lateral_acceleration_m_per_s2')] = u5[:, 4]
    return u


def responses(model, u):
    """Return the outputs of a run from rest, and the rest outputs."""
    x = ModalFilter(model.system.discretize(DT)).run(model.static_state(), u)
    return model.system.output(x, u), model.system.output(model.static_state(), u[0] * 0)


def bus(**changes):
    return VehicleParameters().with_values(**changes)


@pytest.mark.parametrize('changes', [{}, {'sprung_cg_lateral_offset_m': 0.05,
                                          'rod_installation_angle_rad': 0.05,
                                          'rod_axle_end_side': 'left'}])
def test_one_axle_equals_the_5dof_model(changes):
    p = bus(**changes)
    roll_plane = RollPlaneModel(p, ModelOptions(dof=5))
    full = FullVehicleModel(FullVehicleParameters.from_roll_plane(p, x_m=0.8))
    assert full.coordinate_names == ('sprung_z_m', 'sprung_roll_rad', 'axle_y_m', 'axle_z_m',
                                     'axle_roll_rad')
    assert np.allclose(np.sort_complex(np.linalg.eigvals(full.a)),
                       np.sort_complex(np.linalg.eigvals(roll_plane.a)), rtol=1e-13, atol=0)
    u5 = excitation()
    y5 = roll_plane.system.output(ModalFilter(roll_plane.system.discretize(DT)).run(
        roll_plane.static_state(), u5), full_inputs(u5))
    rest5 = roll_plane.system.output(roll_plane.static_state(), full_inputs(np.zeros(5)))
    y, rest = responses(full, full_rows(full, u5, ['axle']))
    # The frames differ by a lateral shift (the full vehicle's origin is under the body's centre
    # plane): motions are compared from rest, the rest state's angles and loads directly.
    for name5, name in PAIRS:
        i, j = roll_plane.system.index(name5), full.system.index(name)
        motion5, motion = y5[:, i] - rest5[i], y[:, j] - rest[j]
        assert np.abs(motion - motion5).max() <= 1e-11 * np.abs(motion5).max(), name
    for name5, name in PAIRS[:3] + PAIRS[5:6]:
        if 'roll' in name:
            assert rest[full.system.index(name)] == pytest.approx(
                rest5[roll_plane.system.index(name5)], rel=1e-12, abs=1e-15)
    if not changes:   # with a level rod the preloads are the roll plane's halves of the weight
        for name5, name in PAIRS[8:]:
            assert rest[full.system.index(name)] == pytest.approx(
                rest5[roll_plane.system.index(name5)], rel=1e-12, abs=1e-6)


def two_identical_axles(p, half_wheelbase_m=2.0):
    one = FullVehicleParameters.from_roll_plane(p)
    axle = one.axles[0]
    axles = (replace(axle, x_m=half_wheelbase_m), replace(axle, x_m=-half_wheelbase_m))
    return replace(one, axle_names=('front', 'rear'), axles=axles)


def test_two_identical_axles_carry_half_the_body_each():
    p = bus(sprung_cg_lateral_offset_m=0.03, rod_installation_angle_rad=0.04)
    half = p.with_values(sprung_mass_kg=p.sprung_mass_kg / 2,
                         sprung_roll_inertia_kg_m2=p.sprung_roll_inertia_kg_m2 / 2)
    roll_plane = RollPlaneModel(half, ModelOptions(dof=5))
    full = FullVehicleModel(two_identical_axles(p))
    u5 = excitation()
    y5 = roll_plane.system.output(ModalFilter(roll_plane.system.discretize(DT)).run(
        roll_plane.static_state(), u5), full_inputs(u5))
    rest5 = roll_plane.system.output(roll_plane.static_state(), full_inputs(np.zeros(5)))
    y, rest = responses(full, full_rows(full, u5, ['front', 'rear']))
    for axle in ('front', 'rear'):
        for name5, name in PAIRS[:6]:
            name = name.replace('axle', axle)
            i, j = roll_plane.system.index(name5), full.system.index(name)
            motion5, motion = y5[:, i] - rest5[i], y[:, j] - rest[j]
            assert np.abs(motion - motion5).max() <= 1e-9 * np.abs(motion5).max(), name
    # Each axle's forces are the half-body roll plane's; the body does not pitch.
    for name5, name in PAIRS[8:]:
        for axle in ('front', 'rear'):
            j = full.system.index(name.replace('axle', axle))
            i = roll_plane.system.index(name5)
            assert np.abs((y[:, j] - rest[j]) - (y5[:, i] - rest5[i])).max() <= 1e-9 * max(
                np.abs(y5[:, i] - rest5[i]).max(), 1.0)
    assert np.abs(y[:, full.system.index('sprung_pitch_rad')]).max() < 1e-12


def test_heave_and_pitch_decouple_from_sway_and_roll_on_a_symmetric_vehicle():
    full = FullVehicleModel(two_identical_axles(bus(), half_wheelbase_m=2.5))
    vertical = [i for i, n in enumerate(full.coordinate_names)
                if n.endswith(('_z_m', 'pitch_rad'))]
    lateral = [i for i in range(full.n_coordinates) if i not in vertical]
    for matrix in (full.mass, full.damping, full.stiffness):
        block = matrix[np.ix_(vertical, lateral)]
        assert np.abs(block).max() <= 1e-12 * np.abs(matrix).max()


def quarter_car_frequencies_hz(body_kg, axle_kg, spring_n_per_m, tyre_n_per_m):
    """Return the undamped two-mass system's two frequencies, in closed form."""
    a = spring_n_per_m / body_kg + (spring_n_per_m + tyre_n_per_m) / axle_kg
    b = spring_n_per_m * tyre_n_per_m / (body_kg * axle_kg)
    root = math.sqrt(a * a - 4 * b)
    return sorted(math.sqrt((a + s * root) / 2) / (2 * math.pi) for s in (-1, 1))


def undamped_frequencies_hz(model, names):
    keep = [model.coordinate_names.index(n) for n in names]
    k = model.stiffness[np.ix_(keep, keep)]
    m = model.mass[np.ix_(keep, keep)]
    return np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(m, k)).real)) / (2 * math.pi)


def two_axle_truck(pitch_inertia_kg_m2):
    truck, _ = load_full_vehicle(config_path('three_axle_truck.yaml'))
    front, rear = truck.axles[0], replace(truck.axles[1], x_m=-2.441)
    body = replace(truck.body, sprung_pitch_inertia_kg_m2=pitch_inertia_kg_m2)
    return replace(truck, body=body, axle_names=('front', 'rear'), axles=(front, rear),
                   bogie_names=(), bogies=())


def test_a_dynamic_index_of_one_gives_two_quarter_cars():
    # I = m a b: the body's front and rear points are conjugate, each axle's two-mass system
    # (the body's share over it) is then exact.
    a_m, b_m, m = 3.757, 2.441, 7200.0
    vehicle = two_axle_truck(m * a_m * b_m)
    model = FullVehicleModel(vehicle)
    found = undamped_frequencies_hz(model, ['sprung_z_m', 'sprung_pitch_rad', 'front_z_m',
                                            'rear_z_m'])
    expected = []
    shares = (b_m / (a_m + b_m), a_m / (a_m + b_m))
    for axle, share in zip(vehicle.axles, shares):
        expected += quarter_car_frequencies_hz(m * share, axle.unsprung_mass_kg,
                                               2 * axle.spring_rate_n_per_m,
                                               2 * axle.tyre_vertical_stiffness_n_per_m)
    assert found == pytest.approx(sorted(expected), rel=1e-12)


def half_car(vehicle):
    """Return seed 002's half-car (its equations 1 to 4) as a state matrix, both sides summed."""
    b = vehicle.body
    (front, rear) = vehicle.axles
    a, c = front.x_m, -rear.x_m
    m = np.diag([b.sprung_mass_kg, b.sprung_pitch_inertia_kg_m2, front.unsprung_mass_kg,
                 rear.unsprung_mass_kg])
    k = np.zeros((4, 4))
    d = np.zeros((4, 4))
    for axle, lever, row in ((front, a, 2), (rear, -c, 3)):
        # Spring compression: axle hop less the body's point over it, z - pitch x (nose down +).
        v = np.zeros(4)
        v[[0, 1, row]] = [-1.0, lever, 1.0]
        k += 2 * axle.spring_rate_n_per_m * np.outer(v, v)
        d += 2 * axle.damping_n_s_per_m * np.outer(v, v)
        k[row, row] += 2 * axle.tyre_vertical_stiffness_n_per_m
        d[row, row] += 2 * axle.tyre_vertical_damping_n_s_per_m
    n = 4
    return np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k),
                                                     -np.linalg.solve(m, d)]])


def test_heave_pitch_and_hop_equal_the_half_car():
    vehicle = two_axle_truck(100000.0)
    model = FullVehicleModel(vehicle)
    names = ['sprung_z_m', 'sprung_pitch_rad', 'front_z_m', 'rear_z_m']
    keep = [model.coordinate_names.index(n) for n in names]
    keep += [k + model.n_coordinates for k in keep]
    # The dampers sit at their own track: their vertical rows are the springs'.
    sub = model.a[np.ix_(keep, keep)]
    assert np.sort_complex(np.linalg.eigvals(sub)) == pytest.approx(
        np.sort_complex(np.linalg.eigvals(half_car(vehicle))), rel=1e-12)
    # Symmetric: the vertical block does not see the lateral one.
    others = [i for i in range(2 * model.n_coordinates) if i not in keep]
    assert np.abs(model.a[np.ix_(keep, others)]).max() <= 1e-9 * np.abs(sub).max()


def test_an_axle_hops_at_its_two_mass_frequency_under_a_fixed_body():
    # The body's mass and inertias 1e6 times larger: each axle on its springs and tyres alone.
    vehicle = two_axle_truck(1e11)
    heavy = replace(vehicle.body, sprung_mass_kg=7.2e9, sprung_roll_inertia_kg_m2=4.6e9)
    model = FullVehicleModel(replace(vehicle, body=heavy))
    modes = full_vehicle_modes(model)
    for name, axle in zip(vehicle.axle_names, vehicle.axles):
        hop = [mode for mode in modes if mode.dominant_motion == f'{name}_vertical']
        expected = math.sqrt(2 * (axle.spring_rate_n_per_m + axle.tyre_vertical_stiffness_n_per_m)
                             / axle.unsprung_mass_kg) / (2 * math.pi)
        assert hop[0].undamped_frequency_hz == pytest.approx(expected, rel=1e-6)


def truck(load=None):
    name = 'three_axle_truck' + (f'_load_{load}' if load else '')
    return load_full_vehicle(config_path(f'{name}.yaml'))[0]


def test_the_seeds_loads_roll_the_body_as_seed_002_table_4():
    rolls = {}
    for load, roll_deg in (('a', 0.0), ('b', 0.969), ('e', 0.484)):
        model = FullVehicleModel(truck(load))
        dy, dz, roll, _ = chassis_cg_displacement(model, model.static_coordinates())
        assert math.degrees(roll) == pytest.approx(roll_deg, abs=5e-4)
        rolls[load] = (dy, roll)
    # Both asymmetric loads roll the chassis about the same axis: its transverse displacement over
    # its roll is one length, and B moves it twice as far as E (seed 002: 5.19 / 2.59 mm).
    lever_b, lever_e = (rolls[k][0] / rolls[k][1] for k in 'be')
    assert lever_b == pytest.approx(lever_e, rel=1e-3)
    assert rolls['b'][0] / rolls['e'][0] == pytest.approx(0.969 / 0.484, rel=1e-3)
    assert rolls['a'][0] == 0.0


def test_the_payloads_combine_into_one_mass_cg_and_inertia():
    v = truck('e')
    props = mass_properties(v)
    masses = [v.body.sprung_mass_kg] + [p.mass_kg for p in v.payloads]
    assert props.mass_kg == pytest.approx(sum(masses))
    points = [(0.0, v.body.sprung_cg_lateral_offset_m, v.body.sprung_cg_height_m)] + [
        (p.x_m, p.y_m, p.z_m) for p in v.payloads]
    cg = np.average(points, axis=0, weights=masses)
    assert props.cg_m == pytest.approx(cg)
    # Payloads in a back corner: J_xy = -sum m dx dy, nonzero, couples roll and pitch.
    jxy = -sum(m * (x - cg[0]) * (y - cg[1]) for m, (x, y, _) in zip(masses, points))
    assert props.inertia_kg_m2[0, 1] == pytest.approx(jxy)
    assert abs(jxy) > 100.0
    box = PayloadParameters(mass_kg=12.0, length_m=1.0, width_m=2.0, height_m=3.0)
    alone = mass_properties(replace(v, payload_names=('box',), payloads=(box,)))
    assert alone.mass_kg == v.body.sprung_mass_kg + 12.0


def test_load_a_settles_from_the_free_pose_more_read_per_axle():
    vehicle = truck('a')
    per_axle = replace(vehicle, axles=tuple(
        replace(a, spring_rate_n_per_m=a.spring_rate_n_per_m / 2,
                tyre_vertical_stiffness_n_per_m=a.tyre_vertical_stiffness_n_per_m / 2)
        for a in vehicle.axles))
    sags = []
    for v in (vehicle, per_axle):
        model = FullVehicleModel(v)
        sags.append(chassis_cg_displacement(model, model.settlement_from_free_pose())[1])
    # Seed 002, Table 3: -24.1 mm. Per wheel station is the nearer reading.
    assert abs(sags[0] + 0.0241) < abs(sags[1] + 0.0241)
    assert sags[1] == pytest.approx(2 * sags[0], rel=1e-9)   # every stiffness halved


def test_gravity_and_the_preloads_balance_at_rest():
    model = FullVehicleModel(truck())
    y = model.system.output(model.static_state(), np.zeros(len(model.input_names)))
    names = model.system.output_names
    tyres = sum(y[names.index(f'{a}_tyre_{s}')] for a in model.vehicle.axle_names
                for s in ('left', 'right'))
    total = mass_properties(model.vehicle).mass_kg + sum(
        a.unsprung_mass_kg for a in model.vehicle.axles)
    assert tyres == pytest.approx(total * model.vehicle.body.gravity_m_per_s2, rel=1e-12)
    assert np.allclose(model.static_state(), 0.0)   # the bare chassis rests in its design pose
    # The walking beam shares the tandem's load by its lever (pivot midway: equally).
    rear = [sum(y[names.index(f'{a}_spring_{s}')] for s in ('left', 'right'))
            for a in ('rear1', 'rear2')]
    assert rear[0] == pytest.approx(rear[1], rel=1e-12)


def test_braking_pitches_the_nose_down_by_the_load_transfer():
    vehicle = two_axle_truck(100000.0)
    model = FullVehicleModel(vehicle)
    u = np.zeros(len(model.input_names))
    u[model.input_names.index('longitudinal_acceleration_m_per_s2')] = -3.0
    q = model.static_coordinates(u)
    pitch = q[model.coordinate_names.index('sprung_pitch_rad')]
    assert pitch > 0.0   # REP 103: + about y is nose down
    y = model.system.output(model.static_state(u), u)
    rest = model.system.output(model.static_state(), 0 * u)
    names = model.system.output_names
    front = sum(y[names.index(f'front_tyre_{s}')] - rest[names.index(f'front_tyre_{s}')]
                for s in ('left', 'right'))
    b = vehicle.body
    expected = b.sprung_mass_kg * 3.0 * (b.sprung_cg_height_m - b.pitch_centre_height_m) / (
        vehicle.axles[0].x_m - vehicle.axles[1].x_m)
    assert front == pytest.approx(expected, rel=1e-9)


def test_the_truck_has_the_modes_of_a_body_on_three_axles():
    modes = full_vehicle_modes(FullVehicleModel(truck('a')))
    body = [m.dominant_motion for m in modes[:4]]
    assert sorted(body) == ['sprung_lateral', 'sprung_pitch', 'sprung_roll', 'sprung_vertical']
    assert all(m.damped_frequency_hz > 8.0 for m in modes[4:])


def undamped(vehicle):
    axles = tuple(replace(a, damping_n_s_per_m=0.0, tyre_vertical_damping_n_s_per_m=0.0,
                          tyre_lateral_damping_n_s_per_m=0.0, lateral_damping_n_s_per_m=0.0)
                  for a in vehicle.axles)
    return replace(vehicle, axles=axles)


def test_the_undamped_truck_keeps_its_energy():
    model = FullVehicleModel(undamped(truck('e')))
    x0 = model.static_state()
    kick = np.zeros_like(x0)
    kick[model.n_coordinates:] = 0.05   # every coordinate set moving from rest
    x = ModalFilter(model.system.discretize(DT)).run(x0 + kick,
                                                     np.zeros((20001, len(model.input_names))))
    energy = model.energy(x)
    assert energy[0] > 0.0
    assert np.abs(energy - energy[0]).max() <= 1e-9 * energy[0]


def mirrored(vehicle):
    """Return the vehicle mirrored in its centre plane (payloads across, rods on the far side)."""
    side = {'left': 'right', 'right': 'left'}
    axles = tuple(replace(a, rod_axle_end_side=side[a.rod_axle_end_side]) for a in vehicle.axles)
    payloads = tuple(replace(p, y_m=-p.y_m) for p in vehicle.payloads)
    b = vehicle.body
    body = replace(b, sprung_cg_lateral_offset_m=-b.sprung_cg_lateral_offset_m,
                   sprung_roll_pitch_product_kg_m2=-b.sprung_roll_pitch_product_kg_m2)
    return replace(vehicle, body=body, axles=axles, payloads=payloads)


@pytest.mark.parametrize('rods', [False, True])
def test_a_mirrored_vehicle_on_the_mirrored_road_mirrors_its_motion(rods):
    vehicle = truck('e')
    if rods:   # every axle on a Panhard rod instead of lateral springs, inclined
        vehicle = replace(vehicle, axles=tuple(replace(a, lateral_location='panhard_rod',
                                                       rod_installation_angle_rad=0.03)
                                               for a in vehicle.axles))
    model, image = FullVehicleModel(vehicle), FullVehicleModel(mirrored(vehicle))
    u = np.zeros((3000, len(model.input_names)))
    u[:, model.input_names.index('road_front_left_m')] = 0.02 * np.sin(np.arange(3000) * 0.01)
    u[:, model.input_names.index('lateral_acceleration_m_per_s2')] = 1.0
    swap = [model.input_names.index(n.replace('left', '#').replace('right', 'left')
                                    .replace('#', 'right')) for n in model.input_names]
    u_image = u[:, swap]
    u_image[:, model.input_names.index('lateral_acceleration_m_per_s2')] *= -1.0
    y, rest = responses(model, u)
    y_image, rest_image = responses(image, u_image)
    names = model.system.output_names
    for name, sign in (('sprung_y_m', -1), ('sprung_roll_rad', -1), ('sprung_z_m', 1),
                       ('sprung_pitch_rad', 1), ('front_tyre_left', 1)):
        other = name.replace('left', 'right') if 'left' in name else name
        i, j = names.index(name), image.system.output_names.index(other)
        motion = y[:, i] - rest[i]
        assert np.abs((y_image[:, j] - rest_image[j]) - sign * motion).max() <= 1e-9 * np.abs(
            motion).max(), name
