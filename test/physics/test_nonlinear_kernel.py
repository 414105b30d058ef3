"""model.nonlinear_kernel: the compiled equations and the fixed-step integrator the node runs."""

from fresh_process import compiled_then_cached
import numpy as np
from panhard_ros.excitation.scenarios import ExcitationSource, ScenarioSettings
from panhard_ros.physics import nonlinear_kernel as kernel
from panhard_ros.physics.discretize import discretize
from panhard_ros.physics.nonlinear import (
    COORDINATE_NAMES,
    INTEGRATION_METHODS,
    method_code,
    N_COORDINATES,
    NonlinearDiscretisation,
    NonlinearRollPlaneModel,
    RecordRunner,
    ROLL_S,
)
from panhard_ros.physics.parameters import load, ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import N_INPUTS, RollPlaneModel
from panhard_ros.resources import vehicle_config
import pytest

BUS = VehicleParameters()
DT = 1e-3
# Tyres that grip without limit, as the thesis's: with the friction limit the tyres slide and
# the energy falls (test_friction_takes_energy_out_and_never_puts_it_in).
GRIP = {'tyre_friction_coefficient': 0.0}


@pytest.fixture(scope='module')
def model():
    return NonlinearRollPlaneModel(BUS)


def run(model, x0, u, dt=DT, method='dop853'):
    """Run the node's integrator over rows of inputs: (states, the runner's event counts)."""
    runner = RecordRunner(NonlinearDiscretisation(model, dt, 'foh', method))
    return runner.run(x0, u), runner.counts()


def test_the_mass_matrix_solve_is_the_mass_matrix(model):
    # The kernel solves M q'' = b by a Schur complement; M of the model's Jacobians times its
    # q'' must give back Q at rest (no velocity terms).
    rng = np.random.default_rng(3)
    for _ in range(20):
        x = model.static_state()
        x[:N_COORDINATES] += rng.normal(scale=[0.01, 0.005, 0.05, 0.05, 0.1])
        u = rng.normal(scale=[0.01, 0.01, 0.1, 0.1, 2.0])
        q = x[:N_COORDINATES]
        np.testing.assert_allclose(model.mass_matrix(q) @ model.accelerations(x, u),
                                   model.generalised_forces(x, u), rtol=1e-10, atol=1e-6)


def test_the_rod_force_is_axial_and_the_outputs_at_rest_are_the_linear_ones(model):
    system = model.system
    x0 = model.static_state()
    y = dict(zip(system.output_names, system.output_of(x0, np.zeros(N_INPUTS), [1, 1])))
    linear = RollPlaneModel(BUS).system
    rest = dict(zip(linear.output_names, linear.output(
        RollPlaneModel(BUS).static_state(), np.zeros(N_INPUTS))))
    for name, value in rest.items():
        assert y[name] == pytest.approx(value, abs=1e-9 * max(1.0, abs(value))), name
    # In a hard left turn, at rest: what the springs, dampers, weight and d'Alembert force
    # leave over on the body is the rod's force; a massless rigid link can only push or pull
    # along itself, so it must be -T along E -> S, T the published tension.
    u = np.zeros(N_INPUTS)
    u[4] = 0.5 * BUS.gravity_m_per_s2
    x = np.concatenate([model.static_coordinates(u), np.zeros(N_COORDINATES),
                        model.rest_anchors_m])
    # (the tyres as statics has them: on the road, their lateral force within friction)
    y = dict(zip(system.output_names, system.output_of(x, u, [kernel.SATURATED] * 2)))
    forces = model._evaluate(x, u)[1]
    body = np.array([forces[kernel.F_BODY_Y], forces[kernel.F_BODY_Z]])
    rod_force = -(body + BUS.sprung_mass_kg * np.array([-u[4], -BUS.gravity_m_per_s2]))
    s, alpha = BUS.axle_end_sign, x[3]
    along = np.array([-s * np.cos(alpha), np.sin(alpha)])   # E -> S
    np.testing.assert_allclose(rod_force, -y['panhard_rod'] * along, atol=1e-6 * abs(
        y['panhard_rod']))
    assert abs(y['panhard_rod']) > 0.5 * BUS.sprung_mass_kg * u[4]


@pytest.mark.slow
@pytest.mark.parametrize('name, duration', [('highway_bus', 4.0), ('heavy_truck', 2.5)])
def test_the_fixed_step_integrator_matches_dop853_on_the_demo_scenario(name, duration):
    """
    Issue 13 item 5: <= 1e-6 of the peak roll against solve_ivp DOP853 at rtol 1e-11.

    Through lift-offs, landings and slides (measured: 6e-13 on the bus, 2e-11 on the truck,
    whose light axle hops and lands sliding from t = 2 s on). RK4 (`integration.method`), the
    switches on its steps' interpolants: within `RK4_ERROR` of it, with the same switches.
    """
    model = NonlinearRollPlaneModel(load(vehicle_config(name))[0])
    source = ExcitationSource(ScenarioSettings(scenario='lane_change_rough_road',
                                               duration_s=duration))
    grid, u = source.model_inputs(duration, DT)
    x0 = model.static_state(u[0])
    fixed, counts = run(model, x0, u)
    fast, fast_counts = run(model, x0, u, method='rk4')

    def inputs(t):
        return np.array([np.interp(t, grid, u[:, i]) for i in range(N_INPUTS)])
    # The inputs have kinks at the source's samples: the reference restarts at each.
    _, reference, switches = model.simulate(x0, inputs, grid[-1], t_eval=grid,
                                            breakpoints_s=source.times(0, len(grid)))
    assert len(switches) >= 4   # lift-offs and landings inside the window
    assert any(switch >= 2 for _, switch, _ in switches)   # and slides
    assert counts['lift_offs_left'] + counts['lift_offs_right'] == sum(
        1 for _, _, mode in switches if mode == 0)
    peak = np.abs(reference[:, ROLL_S]).max()
    assert np.abs(fixed[:, ROLL_S] - reference[:, ROLL_S]).max() <= 1e-6 * peak
    for i, coordinate in enumerate(COORDINATE_NAMES):
        scale = np.ptp(reference[:, i])
        assert np.abs(fixed[:, i] - reference[:, i]).max() <= 1e-6 * scale, coordinate
    assert fast_counts == pytest.approx(counts, rel=1e-3, abs=0)
    error = np.abs(fast[:, ROLL_S] - reference[:, ROLL_S]).max() / peak
    assert error <= RK4_ERROR[name]


# RK4's largest roll error against solve_ivp on the demo scenario, of the peak roll (measured:
# 1.2e-6 on the bus, 3.7e-5 on the truck, its axle hopping from one road bump to the next).
RK4_ERROR = {'highway_bus': 3e-6, 'heavy_truck': 1e-4}


def test_the_hermite_interpolant_is_the_cubic_through_the_steps_ends():
    """`hermite`: the step's ends exactly, and a cubic path through them to round-off."""
    work = kernel.make_work(kernel.RK4_METHOD)
    h = 1e-3
    coefficients = np.random.default_rng(5).normal(size=(4, kernel.N_STATES))

    def path(t):
        return coefficients[0] + t * (coefficients[1] + t * (coefficients[2]
                                                             + t * coefficients[3]))

    def rate(t):
        return coefficients[1] + t * (2.0 * coefficients[2] + 3.0 * t * coefficients[3])
    x = path(0.0)
    work.end[:] = path(h)
    work.stages[0] = rate(0.0)
    work.stages[kernel.DENSE_ROW] = rate(h)
    out = np.empty(kernel.N_STATES)
    for tau in (0.0, 1e-16, 0.3 * h, 0.9 * h, h):
        kernel.hermite(x, work, h, tau, out)
        np.testing.assert_allclose(out, path(tau), rtol=1e-13, atol=1e-15)
    kernel.hermite(x, work, h, h, out)
    assert np.array_equal(out, work.end)
    kernel.hermite(x, work, h, 0.0, out)
    assert np.array_equal(out, x)


def test_energy_is_kept_over_20_s_of_lift_offs_by_the_fixed_step_integrator():
    """Issue 13 item 3: all damping zero, the axle thrown off the road again and again."""
    undamped = NonlinearRollPlaneModel(BUS.with_values(damping_n_s_per_m=0.0, **GRIP))
    assert BUS.tyre_vertical_damping_n_s_per_m == BUS.tyre_lateral_damping_n_s_per_m == 0.0
    x0 = undamped.static_state()
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_z_m')] = 1.2
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_roll_rad')] = 0.3
    u = np.zeros((20001, N_INPUTS))
    states, counts = run(undamped, x0, u)
    assert counts['lift_offs_left'] >= 10 and counts['lift_offs_right'] >= 10
    assert counts['switches_unresolved'] == 0
    energy = np.array([undamped.energy(x) for x in states[::5]])
    excess = energy[0] - undamped.energy(undamped.static_state())
    assert np.ptp(energy) <= 1e-6 * excess


def test_friction_takes_energy_out_and_never_puts_it_in():
    """The same throw with the friction limit: the tyres slide as they land and lift."""
    undamped = NonlinearRollPlaneModel(BUS.with_values(damping_n_s_per_m=0.0))
    assert undamped.params.tyre_friction_coefficient == 1.0
    x0 = undamped.static_state()
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_z_m')] = 1.2
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_roll_rad')] = 0.3
    states, counts = run(undamped, x0, np.zeros((20001, N_INPUTS)))
    assert counts['lift_offs_left'] >= 10 and counts['lift_offs_right'] >= 4
    assert counts['switches_unresolved'] == 0
    energy = np.array([undamped.energy(x) for x in states[::5]])
    excess = energy[0] - undamped.energy(undamped.static_state())
    # Never up by more than the frictionless run's integration error; down by sliding.
    assert np.diff(energy).max() <= 1e-6 * excess
    assert energy[0] - energy[-1] > 0.05 * excess


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck'])
def test_a_slow_ramp_lifts_the_inner_wheel_once_where_statics_does(name):
    """
    Issue 22 item 3: 0 to 1.1 x the first lift over 100 s, at 1 ms, until the vehicle tips.

    The inner wheel lifts once, at the static figure, and does not land again: at zero load
    its tyre carries no lateral force (friction), so nothing is released when it leaves the
    road. With tyres that grip without limit the same ramp on the bus gave 815 lift-offs in the
    last second, and 157 unresolved switches on the truck.
    """
    from panhard_ros.analysis.rollover import first_lift
    model = NonlinearRollPlaneModel(load(vehicle_config(name))[0])
    lift = first_lift(model)
    t = np.arange(0.0, 100.0 + DT / 2, DT)
    u = np.zeros((len(t), N_INPUTS))
    u[:, 4] = 1.1 * lift * t / 100.0
    states, counts = run(model, model.static_state(u[0]), u)
    assert counts == pytest.approx({
        'lift_offs_left': 1, 'lift_offs_right': 0, 'landings_left': 0, 'landings_right': 0,
        'airborne_left_s': counts['airborne_left_s'], 'airborne_right_s': 0.0,
        'switches_unresolved': 0})
    # Where it lifted: the first row with a wheel off the road, against statics.
    on_road = model.system.output(states, u, ['tyre_left_in_contact', 'tyre_right_in_contact'])
    lifted_at = u[np.flatnonzero(on_road.min(axis=1) < 1.0)[0], 4]
    assert lifted_at == pytest.approx(lift, rel=2e-4)
    # It then tipped over: the runner holds the state from there on.
    assert 0.0 < counts['airborne_left_s'] < 0.1 * t[-1]
    assert np.array_equal(states[-1], states[-2])


def test_small_motion_follows_the_linearisation_with_a_quadratic_remainder(model):
    """
    Issue 13 item 2, in time: 1 mm of road and 0.01 g against the model's linearisation.

    The linearisation is the linear 5-DOF model plus the geometric terms (test_nonlinear). The
    remainder is the geometry's second order (a contact point 1.03 m out on an axle rolling by
    1e-3 rad moves by 5e-7 m against 5e-4 m): relative to the response it is proportional to
    the amplitude, about 2e-3 at 1 mm, and halves with it.
    """
    x0 = model.static_state()
    a, b = model.linearised(x0, np.zeros(N_INPUTS))
    step = discretize(a, b, np.zeros(len(x0)), DT, 'foh')
    t = np.arange(0.0, 5.0 + DT / 2, DT)
    w1, w2 = 2 * np.pi * 1.3, 2 * np.pi * 0.6
    errors = []
    for scale in (1.0, 0.5):
        u = np.zeros((len(t), N_INPUTS))
        u[:, 0], u[:, 2] = scale * 1e-3 * np.sin(w1 * t), scale * 1e-3 * w1 * np.cos(w1 * t)
        u[:, 1] = -scale * 0.5e-3 * np.sin(2 * w1 * t)
        u[:, 3] = -scale * 0.5e-3 * 2 * w1 * np.cos(2 * w1 * t)
        u[:, 4] = scale * 0.01 * BUS.gravity_m_per_s2 * np.sin(w2 * t)
        nonlinear, _ = run(model, x0, u)
        z = np.zeros(len(x0))
        linear = np.empty_like(nonlinear)
        linear[0] = x0
        for k in range(len(t) - 1):
            z = step.ad @ z + step.b_current @ u[k] + step.b_next @ u[k + 1]
            linear[k + 1] = x0 + z
        errors.append(np.abs(nonlinear[:, ROLL_S] - linear[:, ROLL_S]).max()
                      / np.abs(linear[:, ROLL_S] - x0[ROLL_S]).max())
    assert errors[0] < 3e-3
    assert errors[1] / errors[0] == pytest.approx(0.5, abs=0.02)


def test_rolled_over_is_past_the_outer_contact_with_a_wheel_up(model):
    p = model.parameter_vector
    x = model.static_state()
    assert not kernel.rolled_over(x, np.zeros(N_INPUTS), np.array([1, 1]), p)
    # Tip the whole vehicle over its right contact (a positive roll lifts the left side) until
    # its cg is past it: about atan(b / h) = 0.75 rad for the bus.
    right = np.array([-BUS.half_tyre_track_m, 0.0])
    for angle, over in ((0.3, False), (0.7, False), (0.8, True), (1.2, True)):
        tipped = x.copy()
        c, s = np.cos(angle), np.sin(angle)
        axle = np.array([x[0], x[1]]) - right
        tipped[0:2] = right + [c * axle[0] - s * axle[1], s * axle[0] + c * axle[1]]
        tipped[2] += angle
        tipped[3] -= BUS.axle_end_sign * angle   # the rod turns with the vehicle
        tipped[4] += angle
        assert kernel.rolled_over(tipped, np.zeros(N_INPUTS), np.array([0, 1]), p) == over
        assert not kernel.rolled_over(tipped, np.zeros(N_INPUTS), np.array([1, 1]), p)


@pytest.mark.parametrize('name', ['highway_bus', 'heavy_truck'])
def test_a_session_model_builds_for_the_shipped_vehicles(name):
    from panhard_ros.physics import parameters
    from panhard_ros.engine.session import build_model
    vehicle, _ = parameters.load(vehicle_config(name))
    built = build_model(vehicle, ModelOptions(kind='nonlinear'), DT, 'foh', 20.0)
    assert built.nonlinear and built.names[-2:] == ('tyre_left_in_contact',
                                                    'tyre_right_in_contact')
    with pytest.raises(parameters.ParameterError, match='model.dof'):
        ModelOptions(kind='nonlinear', dof=9)


STOPS = BUS.with_values(bump_stop_stiffness_n_per_m=2.0e6, bump_stop_clearance_m=0.03,
                        rebound_stop_stiffness_n_per_m=1.0e6, rebound_stop_clearance_m=0.04)


def test_the_stops_add_their_stiffness_beyond_their_clearances():
    plain, stopped = NonlinearRollPlaneModel(BUS), NonlinearRollPlaneModel(STOPS)
    u = np.zeros(N_INPUTS)
    np.testing.assert_array_equal(plain.static_state(), stopped.static_state())
    static = stopped.spring_static_length_m
    for drop, stop in ((0.02, 0.0), (0.05, 0.02), (-0.06, -0.02)):
        # The body lowered by about `drop` on the rod (its angle turned): the springs shorten.
        x = stopped.static_state()
        x[COORDINATE_NAMES.index('rod_angle_rad')] -= np.arcsin(drop / BUS.rod_length_m)
        lengths = np.array([stopped._spring_length(x[:N_COORDINATES], i) for i in range(2)])
        linear = BUS.spring_rate_n_per_m * (stopped.spring_free_length_m - lengths)
        np.testing.assert_allclose(plain.forces(x, u).spring, linear, rtol=1e-9)
        bump = np.maximum(static - STOPS.bump_stop_clearance_m - lengths, 0.0)
        rebound = np.maximum(lengths - static - STOPS.rebound_stop_clearance_m, 0.0)
        assert (bump.max() > 0) == (stop > 0) and (rebound.max() > 0) == (stop < 0)
        np.testing.assert_allclose(stopped.forces(x, u).spring, linear
                                   + STOPS.bump_stop_stiffness_n_per_m * bump
                                   - STOPS.rebound_stop_stiffness_n_per_m * rebound, rtol=1e-9)


def test_energy_is_kept_with_the_stops_struck():
    undamped = NonlinearRollPlaneModel(STOPS.with_values(damping_n_s_per_m=0.0, **GRIP))
    x0 = undamped.static_state()
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_z_m')] = 1.2
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_roll_rad')] = 0.3
    states, counts = run(undamped, x0, np.zeros((5001, N_INPUTS)))
    lengths = np.array([[undamped._spring_length(x[:N_COORDINATES], side) for side in range(2)]
                        for x in states[::5]])
    static = undamped.spring_static_length_m
    assert (lengths < static - STOPS.bump_stop_clearance_m).any()      # the bump stops struck
    assert (lengths > static + STOPS.rebound_stop_clearance_m).any()   # and the rebound stops
    energy = np.array([undamped.energy(x) for x in states[::5]])
    excess = energy[0] - undamped.energy(undamped.static_state())
    # Where a stop engages its stiffness jumps (the force does not). The integrator does not
    # locate these points as it does lift-offs, so a step across one loses the method's order:
    # measured 3.5e-5 of the energy put in over these 5 s (1.2e-13 without stops).
    assert np.ptp(energy) <= 1e-4 * excess


# An air spring (progressive), with table stops: the tables of model.tables.
AIR = {'spring_table_compression_m': [-0.1, -0.05, 0.0, 0.05, 0.1],
       'spring_table_force_n': [-36e3, -20e3, 0.0, 28e3, 70e3],
       'bump_stop_clearance_m': 0.03, 'bump_stop_table_penetration_m': [0.0, 0.01, 0.03],
       'bump_stop_table_force_n': [0.0, 5e3, 60e3], 'rebound_stop_clearance_m': 0.04,
       'rebound_stop_table_penetration_m': [0.0, 0.02],
       'rebound_stop_table_force_n': [0.0, 20e3]}


def bounce_inputs(amplitude_m, frequency_hz, n, a_y=0.0):
    """Rows of a road heaving both tracks sinusoidally (and a constant a_y), 1 ms apart."""
    t = np.arange(n) * DT
    u = np.zeros((n, N_INPUTS))
    w = 2 * np.pi * frequency_hz
    u[:, 0] = u[:, 1] = amplitude_m * np.sin(w * t)
    u[:, 2] = u[:, 3] = amplitude_m * w * np.cos(w * t)
    u[:, 4] = a_y
    return u


def test_tables_of_the_linear_elements_give_the_linear_elements():
    k, c = BUS.spring_rate_n_per_m, BUS.damping_n_s_per_m
    tabled = NonlinearRollPlaneModel(BUS.with_values(
        spring_table_compression_m=[-0.1, 0.1], spring_table_force_n=[-0.1 * k, 0.1 * k],
        damper_table_velocity_m_per_s=[-1.0, 0.0, 2.0], damper_table_force_n=[-c, 0.0, 2 * c],
        bump_stop_clearance_m=0.03, bump_stop_table_penetration_m=[0.0, 0.01],
        bump_stop_table_force_n=[0.0, 2.0e4], **GRIP))
    plain = NonlinearRollPlaneModel(BUS.with_values(bump_stop_clearance_m=0.03,
                                                    bump_stop_stiffness_n_per_m=2.0e6, **GRIP))
    u = bounce_inputs(0.03, 3.0, 3000)
    u[500:, 4] = 3.0
    x0 = plain.static_state()
    (a, a_counts), (b, b_counts) = run(plain, x0, u), run(tabled, x0, u)
    assert a_counts['lift_offs_left'] > 0 and a_counts == pytest.approx(b_counts, abs=1e-9)
    lengths = [plain._spring_length(x[:N_COORDINATES], 1) for x in a]
    assert min(lengths) < plain.spring_static_length_m[1] - 0.03   # the bump stop struck
    assert np.abs(a - b).max() <= 1e-11 * np.abs(a).max()


def test_the_kernel_follows_the_tables():
    vehicle = BUS.with_values(damper_table_velocity_m_per_s=[-0.5, 0.0, 0.3],
                              damper_table_force_n=[-12e3, 0.0, 4e3], **AIR)
    model = NonlinearRollPlaneModel(vehicle)
    rng = np.random.default_rng(7)
    u = np.zeros(N_INPUTS)
    static = model.spring_static_length_m
    for _ in range(20):
        x = model.static_state()
        x[:N_COORDINATES] += rng.normal(0.0, [0.01, 0.03, 0.02, 0.05, 0.04])
        x[N_COORDINATES:2 * N_COORDINATES] = rng.normal(0.0, [0.1, 0.3, 0.2, 0.5, 0.4])
        q, qd = x[:N_COORDINATES], x[N_COORDINATES:2 * N_COORDINATES]
        forces = model.forces(x, u)
        for side in range(2):
            compression = static[side] - model._spring_length(q, side)
            expected = model.spring_static_load_n[side] + vehicle.spring_table.value(compression)
            bump = compression - vehicle.bump_stop_clearance_m
            rebound = -compression - vehicle.rebound_stop_clearance_m
            expected += vehicle.bump_stop_table.value(bump) if bump > 0 else 0.0
            expected -= vehicle.rebound_stop_table.value(rebound) if rebound > 0 else 0.0
            assert forces.spring[side] == pytest.approx(expected, rel=1e-12, abs=1e-6)
            # The damper's compression velocity along its axis, from the points' Jacobians.
            top = model.body_point(q, model._damper_top[side])
            bottom = model.axle_point(q, model._damper_bottom[side])
            axis = (top.position - bottom.position) / np.linalg.norm(top.position
                                                                     - bottom.position)
            velocity = -axis @ (top.jacobian - bottom.jacobian) @ qd
            assert forces.damper[side] == pytest.approx(vehicle.damper_table.value(velocity),
                                                        rel=1e-12, abs=1e-6)


def test_the_spring_energy_is_the_integral_of_its_table():
    model = NonlinearRollPlaneModel(BUS.with_values(**AIR))
    u = np.zeros(N_INPUTS)
    for length_change in (-0.09, -0.045, -0.02, 0.01, 0.035, 0.06, 0.12):
        # Lower or raise the body on the rod, then compare -dE/dlength with the spring's force.
        x = model.static_state()
        x[COORDINATE_NAMES.index('rod_angle_rad')] += np.arcsin(length_change / BUS.rod_length_m)
        length = model._spring_length(x[:N_COORDINATES], 0)
        h = 1e-6
        energy = model._spring_energy
        slope = (energy(length + h, 0) - energy(length - h, 0)) / (2 * h)
        assert -slope == pytest.approx(model.forces(x, u).spring[0], rel=1e-7)
    assert model._spring_energy(model.spring_static_length_m[0], 0) == 0.0


def test_energy_is_kept_with_an_air_spring_and_table_stops():
    undamped = NonlinearRollPlaneModel(BUS.with_values(damping_n_s_per_m=0.0, **AIR, **GRIP))
    x0 = undamped.static_state()
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_z_m')] = 1.2
    x0[N_COORDINATES + COORDINATE_NAMES.index('unsprung_roll_rad')] = 0.3
    states, counts = run(undamped, x0, np.zeros((5001, N_INPUTS)))
    compression = np.array([[undamped.spring_static_length_m[side]
                             - undamped._spring_length(x[:N_COORDINATES], side)
                             for side in range(2)] for x in states[::5]])
    assert compression.max() > 0.03 + 0.01 and compression.min() < -0.04   # both stops struck
    assert compression.max() > 0.05 and compression.min() < -0.1   # and the table's far kinks
    assert counts['lift_offs_left'] > 0 and counts['lift_offs_right'] > 0
    energy = np.array([undamped.energy(x) for x in states[::5]])
    excess = energy[0] - undamped.energy(undamped.static_state())
    # The tables' breakpoints are kinks the integrator steps across (as it does a stop's
    # engagement): measured 6.4e-5 of the energy put in over these 5 s.
    assert np.ptp(energy) <= 2e-4 * excess


@pytest.mark.parametrize('bump_n, rebound_n, sign',
                         [(20e3, 60e3, 1), (40e3, 40e3, 0), (60e3, 20e3, -1)])
def test_a_damper_harder_in_rebound_packs_the_suspension_down(bump_n, rebound_n, sign):
    """Under a steady heave a damper stiffer in rebound than in bump pulls the body down."""
    model = NonlinearRollPlaneModel(BUS.with_values(
        damper_table_velocity_m_per_s=[-1.0, 0.0, 1.0],
        damper_table_force_n=[-rebound_n, 0.0, bump_n]))
    states, counts = run(model, model.static_state(), bounce_inputs(0.01, 2.0, 8000))
    assert counts['lift_offs_left'] == counts['lift_offs_right'] == 0
    compression = np.mean([model.spring_static_length_m[0]
                           - model._spring_length(x[:N_COORDINATES], 0) for x in states[4000:]])
    # Measured: +4.7 mm (rebound 3x bump), -4.7 mm (bump 3x rebound), 1e-5 mm symmetric.
    if sign == 0:
        assert abs(compression) < 1e-4
    else:
        assert sign * compression > 3e-3


def test_the_small_motion_limit_takes_the_tables_rates_at_rest():
    from panhard_ros.physics.nonlinear import small_motion_limit
    vehicle = BUS.with_values(damper_table_velocity_m_per_s=[-1.0, 0.0, 1.0],
                              damper_table_force_n=[-60e3, 0.0, 20e3], **AIR)
    linear = small_motion_limit(vehicle)
    assert linear.params.spring_rate_n_per_m == pytest.approx(480e3)
    assert linear.params.damping_n_s_per_m == pytest.approx(40e3)
    assert small_motion_limit(BUS).params == BUS


def test_the_kernels_method_codes_are_the_methods_places():
    codes = [method_code(name) for name in INTEGRATION_METHODS]
    assert codes == [kernel.DOP853_METHOD, kernel.RK4_METHOD]
    with pytest.raises(ValueError, match="integration.method = 'rk45': one of dop853, rk4"):
        method_code('rk45')


# The classical 4th-order Runge-Kutta tableau (A, b, c), written out.
CLASSICAL_RK4 = (np.array([[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0],
                           [0.0, 0.0, 1.0, 0.0]]),
                 np.array([1.0, 2.0, 2.0, 1.0]) / 6.0, np.array([0.0, 0.5, 0.5, 1.0]))


@pytest.mark.parametrize('method', ['dop853', 'rk4'])
def test_a_step_is_the_whole_tableau(model, method):
    """rk_step is one step of the method's whole tableau (against numpy and the Python model)."""
    from scipy.integrate import DOP853
    tableau_a, tableau_b, tableau_c = ((DOP853.A, DOP853.B, DOP853.C) if method == 'dop853'
                                       else CLASSICAL_RK4)
    rng = np.random.default_rng(3)
    x = model.static_state()
    x[N_COORDINATES:2 * N_COORDINATES] = rng.normal(0.0, [0.1, 0.3, 0.2, 0.5, 0.4])
    # The actuators' columns too: a rod extension moving, an anti-roll moment.
    u0 = np.array([0.01, -0.02, 0.5, -0.3, 2.0, 0.0, 0.01, 0.05, 0.3, 500.0])
    u1 = np.array([0.02, -0.01, 0.4, -0.2, 2.5, 0.0, 0.011, 0.06, 0.2, 800.0])
    dt, t0, h = 1e-3, 2e-4, 7e-4
    mode = np.ones(2, dtype=np.int64)
    work = kernel.make_work(method_code(method))
    fast = np.empty(kernel.N_STATES)
    kernel.rk_step(x, u0, u1, dt, True, t0, h, mode, model.parameter_vector, work, fast)
    stages = np.zeros((len(tableau_b), kernel.N_STATES))
    for s in range(len(tableau_b)):
        fraction = (t0 + tableau_c[s] * h) / dt
        stages[s] = model.derivative(x + h * tableau_a[s, :s] @ stages[:s],
                                     u0 + fraction * (u1 - u0), mode)
    slow = x + h * tableau_b @ stages
    np.testing.assert_allclose(fast, slow, rtol=1e-14, atol=1e-14 * np.abs(x - slow).max())
    assert np.abs(fast - x).max() > 1e-4   # a step that moved
    # Its first stage, the start's rate, is what an RK4 step's interpolant starts from.
    np.testing.assert_allclose(work.stages[0], stages[0], rtol=1e-14, atol=1e-12)


# Run in a fresh process: the rough-road lane change through the node's integrator, its bits.
FRESH_PROCESS_RUN = """
import hashlib
from panhard_ros.excitation.scenarios import ExcitationSource, from_ros_names
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel, run_record
from panhard_ros.physics.parameters import VehicleParameters
source = ExcitationSource(from_ros_names({'scenario': 'lane_change_rough_road', 'seed': 3}))
_, u = source.model_inputs(2.0, 1e-3)
states, counts = run_record(NonlinearRollPlaneModel(VehicleParameters()), u, 1e-3)
print(hashlib.sha1(states.tobytes()).hexdigest(), sorted(counts.items()))
"""


@pytest.mark.slow
def test_a_fresh_compile_and_its_cache_give_the_same_bits(tmp_path):
    # Two fresh processes on one empty numba cache: the first compiles the kernel and writes the
    # cache, the second loads it. fastmath's reassociation made them part at row 696 of this run.
    runs = compiled_then_cached(FRESH_PROCESS_RUN, tmp_path / 'cache')
    assert runs[0] == runs[1]
