"""physics.full_vehicle_nonlinear and its kernel: the nonlinear full vehicle against its limits."""

from dataclasses import replace

from fresh_process import compiled_then_cached
import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.excitation.potholes import seed_pothole_inputs
from panhard_ros.excitation.road import synthesize, thesis_road
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.excitation.wheelbase import wheel_inputs
from panhard_ros.physics import full_vehicle_kernel as kernel
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import (
    FullVehicleParameters, load_full_vehicle,
)
from panhard_ros.physics.kinetostatics import KinetostaticModel
from panhard_ros.physics.nonlinear import (
    COORDINATE_NAMES, INTEGRATION_METHODS, NonlinearDiscretisation, NonlinearRollPlaneModel,
    NonlinearStepper, ROD_ANGLE, ROLL_S, run_record,
)
from panhard_ros.physics.parameters import load, VehicleParameters
from panhard_ros.resources import vehicle_config
import pytest

DT = 1e-3
BUS = VehicleParameters()
LOADS = ('a', 'b', 'e')


def truck(load=None):
    name = 'three_axle_truck' + (f'_load_{load}' if load else '')
    return load_full_vehicle(vehicle_config(f'{name}.yaml'))[0]


class Stepper(NonlinearStepper):
    """The node's stepper on a model at DT, `run(rows)` giving the state after each row."""

    def __init__(self, model, x0, u0, method='dop853'):
        super().__init__(NonlinearDiscretisation(model, DT, 'foh', method), x0, u0)

    def run(self, rows):
        states = np.empty((len(rows), self.model.n_states))
        self.run_rows(np.ascontiguousarray(rows), states)
        return states


def one_axle(p):
    return NonlinearFullVehicleModel(FullVehicleParameters.from_roll_plane(p))


def roll_plane_inputs(u, model):
    """Return the full vehicle's inputs of roll-plane input rows (roads, rates, a_y)."""
    rows = np.zeros((len(u), model.n_inputs))
    rows[:, :5] = u[:, :5]
    return rows


def test_a_one_axle_vehicle_has_the_5_dof_models_coordinates():
    model = one_axle(BUS)
    assert model.coordinate_names == ('axle_y_m', 'axle_z_m', 'axle_roll_rad',
                                      'axle_rod_angle_rad', 'sprung_roll_rad')
    assert len(COORDINATE_NAMES) == model.n_coordinates


@pytest.mark.parametrize('method', INTEGRATION_METHODS)
@pytest.mark.parametrize('name, duration', [('highway_bus', 30.0), ('heavy_truck', 10.0)])
def test_one_axle_equals_the_nonlinear_5_dof_model_over_the_demo_scenario(
        name, duration, method):
    """Issue 25 item 1: to round-off, through every lift-off, landing and slide, either method."""
    p = load(vehicle_config(name))[0]
    reference = NonlinearRollPlaneModel(p)
    model = one_axle(p)
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road',
                                               duration_s=duration))
    _, u = source.model_inputs(duration, DT)
    expected, counts = run_record(reference, u, DT, method=method)
    rows = roll_plane_inputs(u, model)
    np.testing.assert_allclose(model.static_state(rows[0]), expected[0], rtol=0, atol=1e-13)
    stepper = Stepper(model, expected[0], rows[0], method)
    states = stepper.run(rows[1:])
    scale = np.ptp(expected, axis=0)
    assert np.all(np.abs(states - expected[1:]).max(axis=0) <= 1e-10 * scale + 1e-14)
    got = stepper.counts()
    assert counts['lift_offs_left'] + counts['lift_offs_right'] > 0
    for event in ('lift_offs', 'landings'):
        for side in ('left', 'right'):
            assert got[f'{event}_axle_{side}'] == counts[f'{event}_{side}']


def test_each_axle_held_under_a_lateral_force_is_the_kinetostatic_model():
    """Issue 25 item 1: the axle held, a force at the body's cg (thesis section 2.4)."""
    model = one_axle(BUS)
    kinetostatic = KinetostaticModel(BUS)
    held = model.design_coordinates[:3]
    for force in np.linspace(-44.5e3, 44.5e3, 9):
        q = model.static_coordinates(body_force_n=(force, 0.0), held=held)
        state = kinetostatic.solve(force)
        assert q[ROLL_S] == pytest.approx(state.sprung_roll_rad, rel=1e-9, abs=1e-12)
        assert q[ROD_ANGLE] == pytest.approx(state.rod_angle_rad, rel=1e-9, abs=1e-12)
    for direction, sign in (('toward_E', -1.0), ('toward_S', 1.0)):
        case = thesis.KINETOSTATICS[direction]
        q = model.static_coordinates(body_force_n=(sign * thesis.KINETOSTATICS_FORCE_N, 0.0),
                                     held=held)
        assert np.degrees(q[ROLL_S]) == pytest.approx(case['sprung_roll_deg'], rel=0.005)
        assert np.degrees(q[ROD_ANGLE]) == pytest.approx(case['rod_angle_deg'], rel=0.005)


@pytest.mark.parametrize('load', (None,) + LOADS)
def test_the_design_pose_balances_and_the_tyres_carry_the_weight(load):
    vehicle = truck(load)
    model = NonlinearFullVehicleModel(vehicle)
    bare = NonlinearFullVehicleModel(vehicle.with_payloads((), ()))
    # The bare chassis rests in the design pose: its elements carry the design preloads.
    assert np.abs(bare.evaluate(bare.design_state())[0]).max() <= 1e-10
    x = model.static_state()
    assert np.abs(model.evaluate(x)[0]).max() <= 1e-8
    weight = model.total_mass_kg * vehicle.gravity_m_per_s2
    assert model.tyre_loads(x).sum() == pytest.approx(weight, rel=1e-10)


def _hessian(f, q, step=1e-4):
    """Return the central-difference Hessian of a scalar function of q."""
    n = len(q)
    h = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            e_i, e_j = np.eye(n)[i] * step, np.eye(n)[j] * step
            h[i, j] = h[j, i] = (f(q + e_i + e_j) - f(q + e_i - e_j) - f(q - e_i + e_j)
                                 + f(q - e_i - e_j)) / (4 * step * step)
    return h


def _geometric_stiffness(model):
    """
    Return the preloads' and weights' stiffness at the design pose, from the kinematics alone.

    The potential's Hessian less its elastic part: -f H(l) for each spring (f + compression),
    -F H(z) for each tyre's contact, m g H(z) for each cg (the lateral preloads are zero).
    """
    k = kernel
    q0 = model.design_coordinates
    preloads = model.preloads_n
    geometric = np.zeros((len(q0), len(q0)))
    for i, name in enumerate(model.vehicle.axle_names):
        row = model.data.axles[i]
        for side, side_name in enumerate(('left', 'right')):
            top, bottom = int(row[k.A_SPRING_TOP + side]), int(row[k.A_SPRING_BOTTOM + side])

            def length(q, top=top, bottom=bottom):
                return np.linalg.norm(model.point(q, top)[0] - model.point(q, bottom)[0])

            geometric -= preloads[f'{name}_spring_{side_name}'] * _hessian(length, q0)
            tyre = int(row[k.A_TYRE + side])
            geometric -= preloads[f'{name}_tyre_{side_name}'] * _hessian(
                lambda q, tyre=tyre: model.point(q, tyre)[0][1], q0)
        assert abs(preloads[f'{name}_tyre_lateral']) < 1e-6
    g = model.vehicle.gravity_m_per_s2
    for point, mass in model._masses:
        geometric += mass * g * _hessian(lambda q, point=point: model.point(q, point)[0][1], q0)
    return geometric


def _on_rods(vehicle):
    return replace(vehicle, axles=tuple(replace(a, lateral_location='panhard_rod')
                                        for a in vehicle.axles))


@pytest.mark.parametrize('make', [truck, lambda: _on_rods(truck())],
                         ids=['lateral_springs', 'panhard_rods'])
def test_small_motion_is_the_linear_full_vehicle_and_the_geometric_terms(make):
    """
    Issue 25 item 2: M, C and K of the linearisation at the design pose, to 1e-6.

    The nonlinear coordinates map onto the linear ones by T (their Jacobian there); the
    linear model's matrices in them, T^T M T, T^T C T and T^T K T plus the geometric terms,
    are the linearisation's. The design pose is a rest, so the map's curvature adds nothing.
    """
    vehicle = make()
    model, linear = NonlinearFullVehicleModel(vehicle), FullVehicleModel(vehicle)
    n = model.n_coordinates
    q0 = model.design_coordinates
    a, _ = model.linearised(model.design_state(), None)
    mass = model.mass_matrix(q0)
    stiffness, damping = -mass @ a[n:2 * n, :n], -mass @ a[n:2 * n, n:2 * n]
    points = {'sprung': model.data.constants[kernel.G_BODY_CG]}
    points.update({name: model.data.axles[i][kernel.A_CG]
                   for i, name in enumerate(vehicle.axle_names)})

    def linear_coordinates(q):
        values = {}
        for body, point in points.items():
            y, z = model.point(q, int(point))[0]
            values[f'{body}_y_m'], values[f'{body}_z_m'] = y, z
        for name in model.coordinate_names:
            if name.endswith(('_roll_rad', '_pitch_rad')) and 'rod' not in name:
                values[name] = q[model.coordinate_names.index(name)]
        return np.array([values[c] for c in linear.coordinate_names])

    t = np.array([(linear_coordinates(q0 + e) - linear_coordinates(q0 - e)) / 2e-7
                  for e in np.eye(n) * 1e-7]).T
    scale = np.abs(stiffness).max()
    np.testing.assert_allclose(mass, t.T @ linear.mass @ t, rtol=0,
                               atol=1e-6 * np.abs(mass).max())
    np.testing.assert_allclose(damping, t.T @ linear.damping @ t, rtol=0,
                               atol=1e-6 * np.abs(damping).max())
    geometric = _geometric_stiffness(model)
    assert np.abs(geometric).max() > 1e-4 * scale   # the terms are there, and matter
    np.testing.assert_allclose(stiffness, t.T @ linear.stiffness @ t + geometric, rtol=0,
                               atol=1e-6 * scale)


@pytest.mark.parametrize('load', LOADS)
def test_no_tyre_force_is_negative_on_the_seeds_pothole(load):
    """Issue 25 item 3: excitation V, the 50 mm pothole at 60 km/h."""
    vehicle = truck(load)
    model = NonlinearFullVehicleModel(vehicle)
    t = np.arange(15001) * DT
    u = seed_pothole_inputs(vehicle, 'V', 'w50_60', t)
    stepper = Stepper(model, model.static_state(u[0]), u[0])
    states = stepper.run(u[1:])
    loads = np.array([model.tyre_loads(x, row) for x, row in zip(states[12000:], u[12001:])])
    rest = model.tyre_loads(states[0], u[1])
    assert loads.min() >= 0.0
    assert np.abs(loads - rest).max() > 1e3   # the pothole is felt
    counts = stepper.counts()
    assert counts['switches_unresolved'] == 0
    assert set(counts) >= {f'lift_offs_{w}' for w in vehicle.wheel_names}


@pytest.mark.parametrize('method', INTEGRATION_METHODS)
def test_energy_is_kept_over_20_s_of_lift_offs(method):
    """
    Issue 25 item 3: every damper and friction off, the truck thrown off the road.

    DOP853 keeps it (measured: 9e-13 of the excess over rest); RK4 damps the wheels' 20 Hz
    modes numerically, and only takes energy out (measured: 3.5e-4 of it in the 20 s).
    """
    vehicle = truck('e')
    axles = tuple(replace(a, damping_n_s_per_m=0.0, tyre_vertical_damping_n_s_per_m=0.0,
                          tyre_lateral_damping_n_s_per_m=0.0, lateral_damping_n_s_per_m=0.0,
                          tyre_friction_coefficient=0.0) for a in vehicle.axles)
    model = NonlinearFullVehicleModel(replace(vehicle, axles=axles))
    x0 = model.static_state()
    n = model.n_coordinates
    for name, rate in (('sprung_z_m', 0.8), ('sprung_roll_rad', 0.4), ('front_z_m', 1.5)):
        x0[n + model.coordinate_names.index(name)] = rate
    stepper = Stepper(model, x0, np.zeros(model.n_inputs), method)
    states = stepper.run(np.zeros((20000, model.n_inputs)))
    counts = stepper.counts()
    assert all(counts[f'lift_offs_{w}'] >= 10 for w in vehicle.wheel_names)
    energy = np.array([model.energy(x0)] + [model.energy(x) for x in states[19::20]])
    excess = model.energy(x0) - model.energy(model.static_state())
    if method == 'dop853':
        assert np.ptp(energy) <= 1e-6 * excess
    else:
        assert energy[0] - energy[-1] == pytest.approx(np.ptp(energy), rel=1e-3)
        assert 1e-5 * excess < energy[0] - energy[-1] <= 1e-3 * excess


def test_the_mass_matrix_and_forces_are_the_5_dof_models():
    model, reference = one_axle(BUS), NonlinearRollPlaneModel(BUS)
    x = reference.static_state()
    x[:5] += [0.01, -0.02, 0.03, 0.05, -0.04]
    x[5:10] = [0.1, -0.2, 0.3, -0.4, 0.5]
    np.testing.assert_allclose(model.mass_matrix(x[:5]), reference.mass_matrix(x[:5]),
                               rtol=1e-14, atol=1e-10)
    u5 = np.zeros(10)
    u5[[0, 1, 2, 4]] = (0.01, -0.005, 0.2, 3.0)
    uf = roll_plane_inputs(u5[None], model)[0]
    np.testing.assert_allclose(model.derivative(x, uf), reference.derivative(x, u5), rtol=1e-12,
                               atol=1e-12)
    # The outputs by the 5-DOF model's names (its axle is `unsprung`, its forces unprefixed).
    got = dict(zip(model.system.output_names, model.system.output_of(x, uf)))
    expected = dict(zip(reference.system.output_names, reference.system.output_of(x, u5)))
    for name, value in got.items():
        base = name[len('axle_'):] if name.startswith('axle_') else name
        if name.endswith('_in_contact'):
            base = f'tyre_{base[:-len("_in_contact")]}_in_contact'
        elif name.startswith('axle_') and base.split('_')[0] in ('y', 'vy', 'ay', 'z', 'vz',
                                                                 'az', 'roll', 'vroll',
                                                                 'aroll'):
            base = f'unsprung_{base}'
        assert value == pytest.approx(expected[base], rel=1e-12, abs=1e-9), name


def test_the_fixed_step_integrator_matches_dop853_on_the_seeds_pothole():
    """
    Issue 25 item 6: <= 1e-6 of the peak roll against solve_ivp DOP853 at rtol 1e-11.

    Load E, excitation V, the 50 mm pothole at 60 km/h: the second into it (measured: 3e-14
    by DOP853, 3e-9 by RK4, each coordinate within 2e-7 of its range). The reference restarts
    at each of the inputs' samples (their kinks).
    """
    vehicle = truck('e')
    model = NonlinearFullVehicleModel(vehicle)
    t = 12.65 + np.arange(1001) * DT
    u = seed_pothole_inputs(vehicle, 'V', 'w50_60', t)
    x0 = model.static_state(u[0])
    grid = t - t[0]

    def inputs(s):
        return np.array([np.interp(s, grid, u[:, i]) for i in range(u.shape[1])])
    _, reference, _ = model.simulate(x0, inputs, grid[-1], t_eval=grid, breakpoints_s=grid)
    roll = model.coordinate_names.index('sprung_roll_rad')
    peak = np.abs(reference[:, roll] - reference[0, roll]).max()
    assert peak > np.radians(1.0)
    for method, roll_tolerance in (('dop853', 1e-12), ('rk4', 1e-8)):
        fixed = np.vstack([x0, Stepper(model, x0, u[0], method).run(u[1:])])
        assert np.abs(fixed[:, roll] - reference[:, roll]).max() <= roll_tolerance * peak, method
        for i, name in enumerate(model.coordinate_names[:-1]):   # (the beam barely pitches)
            scale = np.ptp(reference[:, i])
            assert np.abs(fixed[:, i] - reference[:, i]).max() <= 1e-6 * scale, (method, name)


def test_rk4_keeps_dop853s_lift_offs_on_a_rough_road():
    """
    The bench's rough road at 60 km/h (load B, a 0.3 g lane change), 3 s and ~90 lift-offs.

    RK4 locates every lift-off, landing and slide on its steps' cubic Hermite interpolants:
    the same count per wheel as DOP853, and none left unresolved (measured: the states within
    1e-4 of each coordinate's range of DOP853's, as DOP853's are of solve_ivp's).
    """
    vehicle = truck('b')
    model = NonlinearFullVehicleModel(vehicle)
    speed = 60 / 3.6
    road = synthesize(thesis_road('rough', speed, 2.06, seed=1), 3.0, DT,
                      min_frequency_hz=0.05, max_frequency_hz=50.0)
    t = np.arange(len(road.left_m)) * DT
    u = wheel_inputs(vehicle, t, road.left_m, road.right_m, speed,
                     0.3 * 9.80665 * np.sin(2 * np.pi * 0.3 * t))
    x0 = model.static_state(u[0])
    runs = {}
    for method in INTEGRATION_METHODS:
        stepper = Stepper(model, x0, u[0], method)
        runs[method] = stepper.run(u[1:]), stepper.counts()
    (dop853, counted), (rk4, rk4_counted) = runs['dop853'], runs['rk4']
    assert sum(counted[f'lift_offs_{w}'] for w in vehicle.wheel_names) >= 60
    assert rk4_counted == pytest.approx(counted, rel=1e-3, abs=0)   # (airborne_s: to 1e-3)
    assert rk4_counted['switches_unresolved'] == 0
    scale = np.ptp(dop853[:, :model.n_coordinates], axis=0)
    assert np.all(np.abs(rk4 - dop853)[:, :model.n_coordinates].max(axis=0) <= 1e-3 * scale)


# Run in a fresh process: the truck on the seeds' pothole and a lane change, through the node's
# integrator, its bits.
FRESH_PROCESS_RUN = """
import hashlib
import numpy as np
from panhard_ros.excitation.potholes import seed_pothole_inputs
from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.nonlinear import NonlinearDiscretisation, RecordRunner
from panhard_ros.resources import vehicle_config
vehicle = load_full_vehicle(vehicle_config('three_axle_truck_load_b.yaml'))[0]
model = NonlinearFullVehicleModel(vehicle)
t = 12.5 + np.arange(2001) * 1e-3
u = seed_pothole_inputs(vehicle, 'III', 'w50_60', t)
u[:, -2] = 5.0 * np.sin(2 * np.pi * 0.5 * (t - t[0]))
for method in ('dop853', 'rk4'):
    runner = RecordRunner(NonlinearDiscretisation(model, 1e-3, 'foh', method))
    states = runner.run(model.static_state(u[0]), u)
    counts = runner.counts()
    print(hashlib.sha1(states.tobytes()).hexdigest(),
          sum(v for name, v in counts.items() if name.startswith('lift_offs')))
"""


@pytest.mark.slow
def test_a_fresh_compile_and_its_cache_give_the_same_bits(tmp_path):
    """The kernel's flags (no reassociation): compiled fresh and loaded from the cache alike."""
    runs = compiled_then_cached(FRESH_PROCESS_RUN, tmp_path / 'cache')
    by_method = runs[0].splitlines()
    assert runs[0] == runs[1] and len(by_method) == 2
    assert all(int(line.split()[1]) > 0 for line in by_method)   # through lift-offs
