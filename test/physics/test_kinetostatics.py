"""Kinetostatic model (ch. 2) against section 2.4 of the thesis, its limits and its table."""

import numpy as np
from panhard_ros.analysis import thesis
from panhard_ros.physics.kinetostatics import ConvergenceError, KinetostaticModel, RollCentreTable
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
import pytest

BUS = VehicleParameters()
F = thesis.KINETOSTATICS_FORCE_N


@pytest.fixture(scope='module')
def model():
    return KinetostaticModel(BUS)


@pytest.mark.parametrize('case,force', [('toward_E', -F), ('toward_S', F)])
def test_section_2_4_figures_within_2_percent(model, case, force):
    ref = thesis.KINETOSTATICS[case]
    s = model.solve(force)
    assert np.degrees(s.sprung_roll_rad) == pytest.approx(ref['sprung_roll_deg'], rel=0.02)
    assert np.degrees(s.rod_angle_rad) == pytest.approx(ref['rod_angle_deg'], rel=0.02)
    assert s.roll_stiffness_nm_per_rad / 1e3 == pytest.approx(
        ref['roll_stiffness_knm_per_rad'], rel=0.02
    )
    assert s.roll_centre_below_cg_m == pytest.approx(ref['roll_centre_below_cg_m'], rel=0.02)
    assert abs(s.cg_y_m) == pytest.approx(ref['cg_lateral_shift_m'], rel=0.05)  # 2 digits printed
    # The thesis prints 0.720 -> 0.721 m (three decimals): a rise well under a millimetre.
    assert s.cg_z_m == pytest.approx(thesis.CG_HEIGHT_ABOVE_AXLE_M[1], abs=1e-3)
    assert s.cg_z_m > thesis.CG_HEIGHT_ABOVE_AXLE_M[0]


def test_rest_state_and_static_roll_stiffness(model):
    s = model.solve(0.0)
    assert s.sprung_roll_rad == 0.0 and s.rod_angle_rad == 0.0
    assert s.cg_z_m == pytest.approx(thesis.CG_HEIGHT_ABOVE_AXLE_M[0], abs=1e-12)
    assert s.spring_force_left_n == pytest.approx(BUS.sprung_mass_kg * BUS.gravity_m_per_s2 / 2)
    # Static roll stiffness within 3 % of both loaded values (section 2.4).
    for case in thesis.KINETOSTATICS.values():
        assert s.roll_stiffness_nm_per_rad / 1e3 == pytest.approx(
            case['roll_stiffness_knm_per_rad'], rel=0.03
        )


def test_axle_roll_adds_sprung_roll(model):
    s = model.solve(0.0, axle_roll_rad=np.radians(3.0))
    assert np.degrees(s.sprung_roll_rad) == pytest.approx(
        thesis.AXLE_ROLL_3_DEG_ADDS_SPRUNG_ROLL_DEG, rel=0.02
    )


def test_asymmetry_between_turn_directions(model):
    """The rod makes left and right turns differ: more roll with F toward S (section 2.4)."""
    toward_e, toward_s = model.solve(-F), model.solve(F)
    assert abs(toward_s.sprung_roll_rad) > abs(toward_e.sprung_roll_rad)


def test_mirrored_vehicle_mirrors_the_solution(model):
    mirrored = KinetostaticModel(BUS.mirrored())
    for force in (-F, -5e3, 12e3):
        a, b = model.solve(force), mirrored.solve(-force)
        assert b.sprung_roll_rad == pytest.approx(-a.sprung_roll_rad, abs=1e-12)
        assert b.rod_angle_rad == pytest.approx(a.rod_angle_rad, abs=1e-12)
        assert b.roll_centre_y_m == pytest.approx(-a.roll_centre_y_m, abs=1e-9)
        assert b.roll_centre_z_m == pytest.approx(a.roll_centre_z_m, abs=1e-9)
        assert b.roll_stiffness_nm_per_rad == pytest.approx(a.roll_stiffness_nm_per_rad, rel=1e-6)


def test_small_force_limit_agrees_with_linear_model(model):
    """
    Roll per newton at F -> 0 against the 5-DOF model with rigid tyres and the overturning term.

    They agree within 3 %: the kinetostatic model resolves the springs' preloads (W/2 each) along
    their axes, which tilt as the body rolls, a geometric stiffness the linear model (vertical
    springs) does not have; it also makes the rod carry 17 % more than the applied force. Without
    the overturning term the linear model is 16 % stiffer, which is the thesis's choice.
    """
    force = 100.0
    s = model.solve(-force)
    kinetostatic = s.sprung_roll_rad / force
    rigid = BUS.with_values(
        tyre_vertical_stiffness_n_per_m=1e13, tyre_lateral_stiffness_n_per_m=1e13
    )
    linear = {}
    for overturning in (False, True):
        m = RollPlaneModel(rigid, ModelOptions(overturning_moment=overturning))
        q = np.linalg.solve(m.stiffness, m.cg_maps['sprung'][0] * -force)
        linear[overturning] = q[m.coordinate_names.index('sprung_roll_rad')] / force
    assert kinetostatic == pytest.approx(linear[True], rel=0.03)
    assert linear[False] == pytest.approx(kinetostatic, rel=0.17)
    assert linear[False] < kinetostatic < linear[True]
    assert -s.rod_force_n == pytest.approx(1.17 * force, rel=0.01)


def test_no_equilibrium_raises_instead_of_returning(model):
    with pytest.raises(ConvergenceError, match='lateral_force_n = 500000'):
        model.solve(500e3)


def test_roll_centre_table_matches_direct_solves(model):
    table = RollCentreTable(model, BUS.sprung_mass_kg * 0.5 * 9.81, nodes_per_side=20)
    assert table.max_error_m < 2e-4
    for force in (-33.3e3, -1.7e3, 0.0, 21.1e3):
        y, z, clipped = table(force)
        s = model.solve(force)
        assert not clipped
        assert y == pytest.approx(s.roll_centre_y_m, abs=2e-4)
        assert z == pytest.approx(s.roll_centre_z_m, abs=2e-4)
    assert table(1e9)[2] and table(-1e9)[2]
    # The node's scalar evaluation is the spline's, at nodes, between them and beyond the ends.
    forces = np.concatenate([np.linspace(table.min_force_n, table.max_force_n, 777), [-1e9, 1e9]])
    scalar = np.array([table(f)[:2] for f in forces])
    np.testing.assert_allclose(scalar, table.centres(forces), rtol=0, atol=1e-12)


def test_roll_centre_table_stops_where_the_suspension_cannot_hold(model):
    table = RollCentreTable(model, 300e3, nodes_per_side=30)
    assert table.max_force_n < 300e3  # no equilibrium beyond about +210 kN
    assert table.min_force_n == pytest.approx(-300e3)
