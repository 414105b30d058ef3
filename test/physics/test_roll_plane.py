"""Linear 5-DOF and 9-DOF roll-plane models: structure, statics, symmetry, thesis figures."""

from pathlib import Path

import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.physics.parameters import load, ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import FORCE_NAMES, load_transfer_ratio, RollPlaneModel
from panhard_ros.physics.stepping import outputs, simulate
import pytest

G = 9.81
BUS = VehicleParameters()
AY = thesis.LATERAL_ACCELERATION_G * G
VARIANTS = [
    (BUS, ModelOptions(dof=5)),
    (BUS, ModelOptions(dof=9)),
    (BUS.with_values(rod_installation_angle_rad=np.radians(3)), ModelOptions(dof=5)),
    (BUS.with_values(rod_installation_angle_rad=np.radians(-3)), ModelOptions(dof=9)),
    (
        BUS.with_values(sprung_cg_lateral_offset_m=0.00519, rod_axle_end_side='left'),
        ModelOptions(),
    ),
    (BUS, ModelOptions(overturning_moment=True)),
]


def static_outputs(model, u):
    x = model.static_state(u)
    return outputs(model, x, np.asarray(u, float))


@pytest.mark.parametrize('params,options', VARIANTS)
def test_matrices_symmetric_and_definite(params, options):
    m = RollPlaneModel(params, options)
    for mat in (m.mass, m.damping, m.stiffness):
        np.testing.assert_allclose(mat, mat.T, rtol=0, atol=1e-9 * np.abs(mat).max())
    assert np.linalg.eigvalsh(m.mass).min() > 0
    assert np.linalg.eigvalsh(m.stiffness).min() > 0
    assert np.linalg.eigvalsh(m.damping).min() > -1e-6 * np.abs(m.damping).max()


@pytest.mark.parametrize('dof', [5, 9])
def test_static_load_paths_balance(dof):
    """At 0.3 g the tyres carry weight and lateral load; the rod carries the sprung share."""
    m = RollPlaneModel(BUS, ModelOptions(dof=dof))
    y = static_outputs(m, [0, 0, 0, 0, AY])
    total_mass = sum(m.masses_kg.values())
    assert y['tyre_left'] + y['tyre_right'] == pytest.approx(total_mass * G, rel=1e-9)
    assert y['spring_left'] + y['spring_right'] == pytest.approx(BUS.sprung_mass_kg * G, rel=1e-9)
    # Road pushes the tyres left (+y) to hold the vehicle in a left turn.
    assert y['tyre_lateral'] == pytest.approx(total_mass * AY, rel=1e-9)
    # The springs are vertical, so the rod alone holds the sprung mass laterally: pushed toward E.
    rod_share = BUS.sprung_mass_kg + (m.masses_kg.get('rod', 0.0) / 2)
    assert y['panhard_rod'] == pytest.approx(-rod_share * AY, rel=1e-3)
    assert y['damper_left'] == pytest.approx(0.0, abs=1e-6)
    # Body leans out of the turn: positive roll lifts the left side, the right tyre carries more.
    assert y['sprung_roll_rad'] > 0 and y['tyre_right'] > y['tyre_left']
    assert y['sprung_y_m'] < 0 and y['unsprung_y_m'] < 0


@pytest.mark.parametrize('dof', [5, 9])
def test_static_response_to_0_3_g_matches_thesis(dof):
    """Section 4.3.1: static roll 3.4 deg, lateral 0.05 m (sprung) and 0.01 m (axle), 15 %."""
    y = static_outputs(RollPlaneModel(BUS, ModelOptions(dof=dof)), [0, 0, 0, 0, AY])
    ref = thesis.HARMONIC_LATERAL
    assert np.degrees(y['sprung_roll_rad']) == pytest.approx(
        ref['static_sprung_roll_deg'], rel=0.15
    )
    assert abs(y['sprung_y_m']) == pytest.approx(ref['static_sprung_lateral_m'], rel=0.15)
    assert abs(y['unsprung_y_m']) == pytest.approx(ref['static_unsprung_lateral_m'], rel=0.15)


CONFIG = Path(__file__).resolve().parents[2] / 'config'


@pytest.mark.parametrize('vehicle', [
    BUS.with_values(sprung_cg_lateral_offset_m=0.05),
    load(CONFIG / 'highway_bus_offset_payload.yaml')[0],
    load(CONFIG / 'heavy_truck_offset_payload.yaml')[0],
], ids=['bus_0.05m', 'highway_bus_offset_payload', 'heavy_truck_offset_payload'])
def test_payload_offset_rolls_toward_the_load(vehicle):
    y = static_outputs(RollPlaneModel(vehicle), np.zeros(5))
    offset = vehicle.sprung_cg_lateral_offset_m
    assert y['sprung_roll_rad'] < 0  # left side down
    assert y['tyre_left'] > y['tyre_right']
    weight = (vehicle.sprung_mass_kg + vehicle.unsprung_mass_kg) * vehicle.gravity_m_per_s2
    assert y['tyre_left'] + y['tyre_right'] == pytest.approx(weight, rel=1e-12)
    # The offset's moment is balanced by the suspension: sum of spring moments = m g delta.
    moment = (y['spring_left'] - y['spring_right']) * vehicle.half_spring_track_m
    assert moment == pytest.approx(
        vehicle.sprung_mass_kg * vehicle.gravity_m_per_s2 * offset, rel=0.02)


@pytest.mark.parametrize('dof', [5, 9])
def test_mirrored_vehicle_and_inputs_give_mirrored_response(dof):
    params = BUS.with_values(
        rod_installation_angle_rad=np.radians(2), sprung_cg_lateral_offset_m=0.01
    )
    a = RollPlaneModel(params, ModelOptions(dof=dof))
    b = RollPlaneModel(params.mirrored(), ModelOptions(dof=dof))
    dt = 1e-3
    t = np.arange(0, 3, dt)
    u = np.column_stack(
        [
            0.01 * np.sin(5 * t),
            0.004 * np.sin(9 * t),
            0.05 * np.cos(5 * t),
            0.036 * np.cos(9 * t),
            2.0 * np.sin(2 * t),
        ]
    )
    u_mirror = u[:, [1, 0, 3, 2, 4]] * [1, 1, 1, 1, -1]
    ya = outputs(a, simulate(a, u, dt), u)
    yb = outputs(b, simulate(b, u_mirror, dt), u_mirror)
    for key in ('y_m', 'roll_rad', 'ay_m_per_s2', 'vroll_rate_rad_per_s'):
        for body in ('sprung', 'unsprung'):
            np.testing.assert_allclose(
                yb[f'{body}_{key}'], -ya[f'{body}_{key}'], atol=1e-12, rtol=1e-9
            )
    for body in ('sprung', 'unsprung'):
        np.testing.assert_allclose(yb[f'{body}_z_m'], ya[f'{body}_z_m'], rtol=1e-9, atol=1e-12)
    for left, right in (('spring_left', 'spring_right'), ('tyre_left', 'tyre_right')):
        np.testing.assert_allclose(yb[left], ya[right], rtol=1e-9)
    np.testing.assert_allclose(yb['tyre_lateral'], -ya['tyre_lateral'], rtol=1e-9, atol=1e-6)
    # The rod's axial force does not change sign in the mirror: tension stays tension.
    np.testing.assert_allclose(yb['panhard_rod'], ya['panhard_rod'], rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize('dof', [5, 9])
def test_undamped_model_conserves_energy(dof):
    params = BUS.with_values(damping_n_s_per_m=0.0, bushing_damping_n_s_per_m=0.0)
    m = RollPlaneModel(params, ModelOptions(dof=dof))
    x0 = np.zeros(m.n_states)
    x0[: m.n_coordinates] = 1e-3
    x0[m.n_coordinates:] = -2e-3
    x = simulate(m, np.zeros((20001, 5)), 1e-3, x0)
    e = m.energy(x)
    assert np.ptp(e) / e[0] < 1e-9


def test_out_of_phase_road_rolls_without_net_bounce():
    m = RollPlaneModel(BUS)
    y = static_outputs(m, [0.01, -0.01, 0, 0, 0])
    assert abs(y['sprung_z_m'] - BUS.sprung_cg_height_m) < 1e-12
    assert abs(y['unsprung_z_m'] - BUS.unsprung_cg_height_m) < 1e-12
    assert y['unsprung_roll_rad'] == pytest.approx(0.02 / (2 * BUS.half_tyre_track_m), rel=1e-6)


def test_overturning_moment_lowers_roll_stiffness_and_can_be_unstable():
    plain = static_outputs(RollPlaneModel(BUS), [0, 0, 0, 0, AY])['sprung_roll_rad']
    full = static_outputs(
        RollPlaneModel(BUS, ModelOptions(overturning_moment=True)), [0, 0, 0, 0, AY]
    )['sprung_roll_rad']
    assert full > plain * 1.1
    with pytest.raises(ValueError, match='not positive definite'):
        RollPlaneModel(
            BUS.with_values(spring_rate_n_per_m=50e3), ModelOptions(overturning_moment=True)
        )


def test_output_names_cover_the_force_contract():
    names = RollPlaneModel(BUS).output_maps()[0]
    for name in FORCE_NAMES:
        assert name in names


def test_load_transfer_ratio_is_bounded_and_counts_lift_off_as_one():
    assert load_transfer_ratio(50e3, 150e3) == pytest.approx(0.5)
    assert load_transfer_ratio(-2e3, 120e3) == 1.0
    assert load_transfer_ratio(120e3, -1.0) == -1.0
    assert load_transfer_ratio(-1.0, -1.0) == 0.0
    left, right = np.array([50e3, -2e3, -1.0, 3e4]), np.array([150e3, 120e3, -1.0, 7.7e3])
    scalars = [load_transfer_ratio(float(a), float(b)) for a, b in zip(left, right)]
    assert all(isinstance(r, float) for r in scalars)
    np.testing.assert_array_equal(scalars, load_transfer_ratio(left, right))
    np.testing.assert_allclose(load_transfer_ratio(np.array([50e3, -2e3, -1.0]),
                                                   np.array([150e3, 120e3, -1.0])), [0.5, 1.0, 0])
