"""model.nonlinear: its static limit is the kinetostatic model, small motion the linear one."""

import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.physics.kinetostatics import KinetostaticModel
from panhard_ros.physics.nonlinear import (
    COORDINATE_NAMES,
    N_COORDINATES,
    NonlinearRollPlaneModel,
    ROD_ANGLE,
    ROLL_S,
    ROLL_U,
    Y_U,
    Z_U,
)
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import N_INPUTS, ROD_EXTENSION, RollPlaneModel
import pytest

BUS = VehicleParameters()


@pytest.fixture(scope='module')
def model():
    return NonlinearRollPlaneModel(BUS)


def held(psi=0.0):
    return np.array([0.0, BUS.unsprung_cg_height_m, psi])


def test_the_nominal_pose_is_the_static_equilibrium(model):
    np.testing.assert_allclose(model.static_coordinates(), model.nominal_coordinates, atol=1e-12)
    forces = model.forces(model.static_state(), np.zeros(N_INPUTS))
    weight = (BUS.sprung_mass_kg + BUS.unsprung_mass_kg) * BUS.gravity_m_per_s2
    assert forces.tyre_vertical.sum() == pytest.approx(weight, rel=1e-12)
    assert forces.spring == pytest.approx([BUS.sprung_mass_kg * BUS.gravity_m_per_s2 / 2] * 2,
                                          rel=1e-9)


def test_static_limit_is_the_kinetostatic_model(model):
    # Axle held, a lateral force at the sprung cg: the kinetostatic model's equilibrium.
    kinetostatic = KinetostaticModel(BUS)
    for force in np.linspace(-44.5e3, 44.5e3, 9):
        q = model.static_coordinates(sprung_force_n=(force, 0.0), held=held())
        state = kinetostatic.solve(force)
        assert q[ROLL_S] == pytest.approx(state.sprung_roll_rad, rel=1e-9, abs=1e-12)
        assert q[ROD_ANGLE] == pytest.approx(state.rod_angle_rad, rel=1e-9, abs=1e-12)
        cg = model.sprung_cg(q).position
        assert cg[0] == pytest.approx(state.cg_y_m, abs=1e-9)
        assert cg[1] - BUS.unsprung_cg_height_m == pytest.approx(state.cg_z_m, abs=1e-9)


@pytest.mark.parametrize('direction,sign', [('toward_E', -1.0), ('toward_S', 1.0)])
def test_static_limit_gives_the_thesis_figures(model, direction, sign):
    # Section 2.4 (the bus has E on the right: a force toward E is -y).
    case = thesis.KINETOSTATICS[direction]
    force = sign * thesis.KINETOSTATICS_FORCE_N
    q = model.static_coordinates(sprung_force_n=(force, 0.0), held=held())
    assert np.degrees(q[ROLL_S]) == pytest.approx(case['sprung_roll_deg'], rel=0.005)
    assert np.degrees(q[ROD_ANGLE]) == pytest.approx(case['rod_angle_deg'], rel=0.005)


def test_static_limit_with_the_axle_rolled(model):
    # Section 2.5.2: an axle roll of +3 deg adds about 3.6 deg of sprung roll.
    psi = np.radians(3.0)
    q = model.static_coordinates(held=held(psi))
    assert q[ROLL_S] == pytest.approx(KinetostaticModel(BUS).solve(0.0, psi).sprung_roll_rad,
                                      rel=1e-9)
    assert np.degrees(q[ROLL_S]) == pytest.approx(thesis.AXLE_ROLL_3_DEG_ADDS_SPRUNG_ROLL_DEG,
                                                  rel=0.02)


def _to_linear_coordinates(model, q0):
    """Jacobian of the linear 5-DOF model's coordinates with respect to the nonlinear ones."""
    reference = np.array([BUS.axle_end_sign * BUS.rod_body_half_track_m, 0.0])

    def linear(q):
        return np.array([model.body_point(q, reference).position[1], q[ROLL_S], q[Y_U], q[Z_U],
                         q[ROLL_U]])
    t = np.empty((N_COORDINATES, N_COORDINATES))
    for i in range(N_COORDINATES):
        dq = np.zeros(N_COORDINATES)
        dq[i] = 1e-7
        t[:, i] = (linear(q0 + dq) - linear(q0 - dq)) / 2e-7
    return t


def _geometric_in_linear(model):
    """Return the geometric roll terms as a stiffness matrix in the linear 5-DOF coordinates."""
    terms = model.geometric_roll_stiffness()
    geometric = np.zeros((N_COORDINATES, N_COORDINATES))
    tilt = terms['spring_preload_tilt']
    geometric[np.ix_([1, 4], [1, 4])] = [[tilt, -tilt], [-tilt, tilt]]   # theta_s, theta_u
    geometric[4, 4] += terms['tyre_preload'] + terms['sprung_weight_at_rod']
    return geometric


def test_small_motion_limit_is_the_linear_model(model):
    """
    Check the linearisation about rest against the linear 5-DOF model, to 1e-6.

    It is the linear model with the overturning term plus the geometric roll stiffness the
    linear model leaves out (`geometric_roll_stiffness`).
    """
    linear = RollPlaneModel(BUS, ModelOptions(dof=5, overturning_moment=True))
    assert linear.coordinate_names == ('sprung_z_m', 'sprung_roll_rad', 'unsprung_y_m',
                                       'unsprung_z_m', 'unsprung_roll_rad')
    x0 = model.static_state()
    a, b = model.linearised(x0, np.zeros(N_INPUTS))
    mass = model.mass_matrix(x0[:N_COORDINATES])
    n = N_COORDINATES
    t_inv = np.linalg.inv(_to_linear_coordinates(model, x0[:n]))

    def in_linear(matrix):
        return t_inv.T @ matrix @ t_inv

    stiffness = in_linear(-mass @ a[n:2 * n, :n])
    damping = in_linear(-mass @ a[n:2 * n, n:2 * n])
    geometric = _geometric_in_linear(model)
    scale = np.abs(linear.stiffness).max()
    assert np.abs(in_linear(mass) - linear.mass).max() < 1e-6 * np.abs(linear.mass).max()
    assert np.abs(damping - linear.damping).max() < 1e-6 * np.abs(linear.damping).max()
    assert np.abs(stiffness - linear.stiffness - geometric).max() < 1e-6 * scale
    inputs = t_inv.T @ (mass @ b[n:2 * n])
    # Every input but the rod's extension: the linear models have no stiffness against it (a
    # rigid shift of the body), the nonlinear model has its weight's and the tilted springs'
    # preload (test_a_held_extension_...).
    others = [i for i in range(N_INPUTS) if i != ROD_EXTENSION]
    assert (np.abs(inputs[:, others] - linear.input_matrix[:, others]).max()
            < 1e-6 * np.abs(linear.input_matrix).max())
    np.testing.assert_array_equal(linear.input_matrix[:, ROD_EXTENSION], 0.0)
    # The geometric terms are small beside the roll stiffness, but far above 1e-6.
    assert 1e-3 < abs(geometric[4, 4]) / linear.stiffness[4, 4] < 2e-2
    tilt = model.geometric_roll_stiffness()['spring_preload_tilt']
    assert tilt == pytest.approx(BUS.sprung_mass_kg * BUS.gravity_m_per_s2 * 0.42 * 0.1 / 0.52,
                                 rel=1e-9)


def _frequencies_hz(a):
    return np.sort([value.imag / (2 * np.pi) for value in np.linalg.eigvals(a)
                    if value.imag > 0])


def test_its_modes_beside_the_linear_ones(model):
    # The linearisation's modes (the anchors held: on the road they do not move) are those of
    # the linear model with the overturning term and the geometric roll terms; the table in
    # doc/validation.md lists them beside the linear models' and the thesis's.
    x0 = model.static_state()
    a, _ = model.linearised(x0, np.zeros(N_INPUTS))
    n = N_COORDINATES
    # The anchors add two zero roots: on the road they do not move.
    assert np.count_nonzero(np.abs(np.linalg.eigvals(a)) < 1e-6) == 2
    nonlinear = _frequencies_hz(a[:2 * n, :2 * n])
    linear = RollPlaneModel(BUS, ModelOptions(dof=5, overturning_moment=True))
    geometric = _geometric_in_linear(model)
    minv = np.linalg.inv(linear.mass)
    with_terms = np.block([[np.zeros((n, n)), np.eye(n)],
                           [-minv @ (linear.stiffness + geometric), -minv @ linear.damping]])
    np.testing.assert_allclose(nonlinear, _frequencies_hz(with_terms), rtol=1e-6)
    # Beside the linear model with the overturning term: the spring tilt stiffens the sprung
    # roll by about 1.3 %, the preloads soften the axle's roll by about 0.4 %.
    plain = _frequencies_hz(linear.a)
    assert nonlinear[0] / plain[0] == pytest.approx(1.013, abs=0.002)
    assert nonlinear[4] / plain[4] == pytest.approx(0.996, abs=0.001)


def test_a_wheel_off_the_road_carries_nothing(model):
    x = model.static_state()
    x[Z_U] += 0.2   # the axle lifted 0.2 m: both wheels off the road
    forces = model.forces(x, np.zeros(N_INPUTS))
    assert not forces.in_contact.any()
    assert forces.tyre_vertical.tolist() == [0.0, 0.0]
    assert forces.tyre_lateral.tolist() == [0.0, 0.0]
    # On the road again, pressed 1 cm further: each tyre carries its share plus k_t 0.01.
    x[Z_U] -= 0.21
    forces = model.forces(x, np.zeros(N_INPUTS))
    assert forces.in_contact.all() and forces.tyre_vertical.min() > 0


def _thrown(friction=0.0, **rates):
    """Return an undamped bus at rest but for the given coordinate rates, and no inputs."""
    undamped = NonlinearRollPlaneModel(BUS.with_values(damping_n_s_per_m=0.0,
                                                       tyre_friction_coefficient=friction))
    x0 = undamped.static_state()
    for name, rate in rates.items():
        x0[N_COORDINATES + COORDINATE_NAMES.index(name)] = rate
    return undamped, x0, np.zeros(N_INPUTS)


def test_energy_is_conserved_without_damping():
    # The equations of motion and the energy agree: with the dampers off, a free vibration
    # (the axle thrown up at 5 cm/s, the tyres on the road) keeps its energy.
    undamped, x0, u = _thrown(unsprung_z_m=0.05, sprung_roll_rad=0.02)
    _, states, _ = undamped.simulate(x0, u, 1.0)
    assert all(undamped.forces(x, u).in_contact.all() for x in states)
    energy = np.array([undamped.energy(x) for x in states])
    v0 = x0[N_COORDINATES:2 * N_COORDINATES]
    kinetic = 0.5 * v0 @ undamped.mass_matrix(x0[:N_COORDINATES]) @ v0
    assert np.ptp(energy) < 1e-9 * kinetic
    assert np.ptp(states[:, ROLL_S]) > 1e-3   # it did move


def test_energy_is_conserved_without_damping_through_lift_offs():
    # The axle thrown up at 1.2 m/s: the wheels leave the road and land, one at a time, over
    # and over; without a friction limit a lifted tyre's lateral deflection is held until it
    # lands.
    undamped, x0, u = _thrown(unsprung_z_m=1.2, unsprung_roll_rad=0.3)
    _, states, _ = undamped.simulate(x0, u, 1.5)
    contacts = np.array([[undamped.tyre_compression(x, u, side) > 0 for side in range(2)]
                         for x in states])
    switches = np.count_nonzero(np.diff(contacts.astype(int), axis=0))
    assert switches >= 4 and not contacts.all(axis=1).all() and contacts[-1].any()
    energy = np.array([undamped.energy(x, u) for x in states])
    kinetic = energy[0] - undamped.energy(undamped.static_state(), u)
    assert np.ptp(energy) < 1e-6 * kinetic
    # On the road a tyre's anchor stays where it is; off it, it follows the tyre.
    anchors = states[:, 2 * N_COORDINATES:]
    for side in range(2):
        on = contacts[:-1, side] & contacts[1:, side]
        off = ~contacts[:-1, side] & ~contacts[1:, side]
        assert np.abs(np.diff(anchors[:, side])[on]).max() == 0.0
        assert np.abs(np.diff(anchors[:, side])[off]).max() > 1e-4


def test_sliding_tyres_only_ever_take_energy_out():
    # The same throw with friction (mu 1): the tyres slide as they land and lift, so the energy
    # falls, and never rises (friction works against the slide; the sliding tyre's spring is
    # held where it carries exactly the friction force, so it stores no more).
    undamped, x0, u = _thrown(friction=1.0, unsprung_z_m=1.2, unsprung_roll_rad=0.3)
    _, states, switches = undamped.simulate(x0, u, 1.5)
    slides = [s for s in switches if s[1] >= 2]
    assert len(slides) >= 4 and any(s[1] < 2 for s in switches)
    energy = np.array([undamped.energy(x, u) for x in states])
    kinetic = energy[0] - undamped.energy(undamped.static_state(), u)
    assert np.diff(energy).max() < 1e-9 * kinetic
    assert energy[0] - energy[-1] > 1e-3 * kinetic
    # On the road no tyre pulls more than friction allows.
    for x in states:
        forces = undamped.forces(x, u)
        assert np.all(np.abs(forces.tyre_lateral) <= forces.tyre_vertical + 1e-6)
