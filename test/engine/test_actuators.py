"""engine.actuators and the actuator inputs: lags, commands and time-outs, and their physics."""

import math

import numpy as np
from panhard_ros.engine.acceptance import InputLimits
from panhard_ros.engine.actuators import ActuatorSettings, Lag
from panhard_ros.engine.session import build_model, SimulationSession
from panhard_ros.physics.drawing import point_on
from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel
from panhard_ros.physics.parameters import ModelOptions, ParameterError, VehicleParameters
from panhard_ros.physics.roll_plane import (
    ANTI_ROLL_MOMENT,
    N_INPUTS,
    ROD_EXTENSION,
    ROD_FORCE,
    RollPlaneModel,
)
from panhard_ros.ros.message_batches import offer_message
import pytest
from session_driving import command, run_to

BUS = VehicleParameters()
STEP_S = 0.001


def actuators(**values):
    return ActuatorSettings.from_parameters({f'actuator.{k}': v for k, v in values.items()})


def outputs_at(model, u):
    """Return the named outputs of a model's static state under constant inputs u."""
    u = np.asarray(u, float)
    y = model.system.output_of(np.concatenate([model.static_state(u), u])) if isinstance(
        model, RollPlaneModel) else model.system.output_of(model.static_state(u), u)
    return dict(zip(model.system.output_names, y))


# --- the lag --------------------------------------------------------------------------------
def test_a_lag_follows_a_step_as_one_minus_the_exponential():
    lag = Lag(limit=100.0, rate_limit=1e9, time_constant_s=0.02, step_s=STEP_S)
    values = [lag.step(10.0) for _ in range(100)]
    t = STEP_S * np.arange(1, 101)
    np.testing.assert_allclose(values, 10.0 * (1.0 - np.exp(-t / 0.02)), rtol=1e-12)


def test_a_lag_is_held_to_its_rate_and_its_limit():
    lag = Lag(limit=5.0, rate_limit=50.0, time_constant_s=0.0, step_s=STEP_S)
    values = np.array([lag.step(8.0) for _ in range(200)])
    assert np.max(np.diff(np.concatenate([[0.0], values]))) == pytest.approx(0.05)
    assert values[-1] == 5.0 and values[99] == pytest.approx(5.0)   # 50 per s to the limit


# --- commands, time-outs, the session ---------------------------------------------------------
@pytest.fixture(scope='module')
def linear_built():
    return build_model(BUS, ModelOptions(), STEP_S, 'foh', 2 * 9.80665)


def anti_roll_session(built, **more):
    settings = actuators(anti_roll_enabled=True, anti_roll_time_constant_s=0.0, **more)
    session = SimulationSession(built, InputLimits.from_parameters({}), actuators=settings)
    session.tick(10.0)
    return session


def test_a_command_is_held_from_its_stamp_and_the_applied_moment_follows(linear_built):
    session = anti_roll_session(linear_built)
    assert session.topics[-1] == 'anti_roll_command'
    assert offer_message(session, 'anti_roll_command', command(10.05, 'anti_roll', [2000.0]), None,
                         10.0) is None
    run_to(session, 10.05)
    assert session.outputs()['anti_roll_moment_n_m'] == 0.0   # from the step after its stamp
    run_to(session, 10.1)
    assert session.outputs()['anti_roll_moment_n_m'] == 2000.0
    assert session.sim.stepper.u[ANTI_ROLL_MOMENT] == 2000.0
    assert session.accepted['anti_roll_command'] == 1


def test_bad_commands_are_refused_by_reason_naming_the_field_and_the_limit(linear_built):
    session = anti_roll_session(linear_built, anti_roll_moment_limit_n_m=5000.0)
    assert offer_message(session, 'anti_roll_command', command(10.0, 'anti_roll', [math.nan]),
                         None, 10.0).reason == 'non_finite'
    beyond = offer_message(session, 'anti_roll_command', command(10.0, 'anti_roll', [6000.0]),
                           None, 10.0)
    assert beyond.reason == 'out_of_range'
    assert str(beyond) == ('out_of_range: anti_roll_command.effort[anti_roll] = 6000.0 N m: '
                           '|value| > actuator.anti_roll_moment_limit_n_m = 5000.0')
    wrong = offer_message(session, 'anti_roll_command', command(10.0, 'anti_roll_bar', [1.0]),
                          None, 10.0)
    assert wrong.reason == 'malformed' and 'expected ["anti_roll"]' in str(wrong)
    empty = offer_message(session, 'anti_roll_command', command(10.0, 'anti_roll'), None, 10.0)
    assert empty.reason == 'malformed' and 'effort has 0 values' in str(empty)
    assert offer_message(session, 'anti_roll_command', command(9.0, 'anti_roll', [1.0]), None,
                         10.0).reason == 'stale'
    assert dict(session.rejected['anti_roll_command']) == {
        'non_finite': 1, 'out_of_range': 1, 'malformed': 2, 'stale': 1}
    run_to(session, 10.2)
    assert session.outputs()['anti_roll_moment_n_m'] == 0.0   # nothing accepted: passive


def test_without_a_fresh_command_the_actuator_goes_to_zero_and_says_so(linear_built):
    session = anti_roll_session(linear_built)   # command_timeout_s 0.1
    offer_message(session, 'anti_roll_command', command(10.0, 'anti_roll', [3000.0]), None, 10.0)
    run_to(session, 10.1)
    assert session.outputs()['anti_roll_moment_n_m'] == 3000.0
    run_to(session, 10.3)
    actuation = session.sim.actuation
    assert session.outputs()['anti_roll_moment_n_m'] == 0.0
    assert actuation.timeouts['anti_roll'] == 1 and actuation.timed_out('anti_roll')
    run_to(session, 10.5)
    assert actuation.timeouts['anti_roll'] == 1   # counted once per time-out
    offer_message(session, 'anti_roll_command', command(10.5, 'anti_roll', [-1000.0]), None, 10.5)
    run_to(session, 10.55)
    assert session.outputs()['anti_roll_moment_n_m'] == -1000.0
    assert not actuation.timed_out('anti_roll')


def test_a_force_along_a_rigid_rod_is_refused_naming_the_parameter(linear_built):
    with pytest.raises(ParameterError, match=r"actuator.panhard_rod_mode = 'force' needs "
                                             r'model.kind linear with model.dof 9'):
        build_model(BUS, ModelOptions(), STEP_S, 'foh', 19.6, actuators(panhard_rod_mode='force'))
    with pytest.raises(ParameterError, match='model.dof 9'):
        SimulationSession(linear_built, InputLimits(), actuators=actuators(
            panhard_rod_mode='force'))
    build_model(BUS, ModelOptions(dof=9), STEP_S, 'foh', 19.6, actuators(panhard_rod_mode='force'))


# --- the physics of the inputs ----------------------------------------------------------------
@pytest.mark.parametrize('dof', [5, 9])
def test_an_anti_roll_moment_is_taken_by_the_springs_alone(dof):
    """
    Balance an internal moment between body and axle with the springs.

    There is no lateral load, so the rod carries nothing, the springs' couple balances the
    moment and the tyres share the weight evenly.
    """
    model = RollPlaneModel(BUS, ModelOptions(dof=dof))
    u = np.zeros(N_INPUTS)
    u[ANTI_ROLL_MOMENT] = 10000.0
    y = outputs_at(model, u)
    s = BUS.half_spring_track_m
    assert (y['spring_right'] - y['spring_left']) * s == pytest.approx(10000.0, rel=1e-9)
    assert y['sprung_roll_rad'] > y['unsprung_roll_rad']   # + about x on the body
    assert y['tyre_left'] == pytest.approx(y['tyre_right'], rel=1e-12)
    assert abs(y['panhard_rod']) < 1e-6


def test_the_nonlinear_model_takes_the_moment_as_the_linear_one_in_small_motion():
    u = np.zeros(N_INPUTS)
    u[ANTI_ROLL_MOMENT] = 3000.0
    nonlinear = outputs_at(NonlinearRollPlaneModel(BUS), u)
    passive = outputs_at(NonlinearRollPlaneModel(BUS), np.zeros(N_INPUTS))
    linear = outputs_at(RollPlaneModel(BUS, ModelOptions(overturning_moment=True)), u)
    relative = nonlinear['sprung_roll_rad'] - passive['sprung_roll_rad']
    assert relative == pytest.approx(linear['sprung_roll_rad'], rel=0.03)


def test_a_rigid_rods_extension_is_the_distance_from_e_to_s():
    """Linear: (d_S - d_E) . n = extension; nonlinear: |S - E| = L + extension, exactly."""
    linear = RollPlaneModel(BUS)
    g = linear.geometry
    n = np.array(g.rod_direction)
    u = np.zeros(N_INPUTS)
    u[ROD_EXTENSION] = 0.004
    u[4] = 1.5
    y = outputs_at(linear, u)

    def moved(body, point):
        """Return a body point's displacement, small angles (the linear model's kinematics)."""
        rest = g.sprung_cg if body == 'sprung' else g.unsprung_cg
        roll = y[f'{body}_roll_rad']
        return np.array([y[f'{body}_y_m'] - rest[0] - roll * (point[1] - rest[1]),
                         y[f'{body}_z_m'] - rest[1] + roll * (point[0] - rest[0])])
    assert abs(y['sprung_roll_rad']) > 0.005
    d = moved('sprung', g.rod_body_joint) - moved('unsprung', g.rod_axle_joint)
    assert d @ n == pytest.approx(0.004, rel=1e-9)
    model = NonlinearRollPlaneModel(BUS)
    for extension in (0.0, 0.02, -0.03):
        u[ROD_EXTENSION] = extension
        y = outputs_at(model, u)
        distance = np.hypot(*np.subtract(point_on(g, y, 'sprung', g.rod_body_joint),
                                         point_on(g, y, 'unsprung', g.rod_axle_joint)))
        assert distance == pytest.approx(BUS.rod_length_m + extension, abs=1e-12)


def test_a_force_beside_the_9dof_rod_is_carried_back_by_it():
    model = RollPlaneModel(BUS, ModelOptions(dof=9))
    u = np.zeros(N_INPUTS)
    u[ROD_FORCE] = 5000.0
    y = outputs_at(model, u)
    passive = outputs_at(model, np.zeros(N_INPUTS))
    # No lateral load: the passive rod pushes back what the actuator pulls (the springs, nearly
    # vertical, take the rest).
    assert y['panhard_rod'] - passive['panhard_rod'] == pytest.approx(-5000.0, rel=0.02)
    assert y['sprung_y_m'] != passive['sprung_y_m']   # through the bushings' give


@pytest.mark.parametrize('kind', ['linear', 'nonlinear'])
def test_a_commanded_extension_moves_the_body_as_its_velocity_says(kind):
    """
    Lengthen the rod by a lagged, rate-limited step.

    The body goes where the extension puts it, and its published velocity is the rate of its
    published position.
    """
    built = build_model(BUS, ModelOptions(kind=kind), STEP_S, 'foh', 19.6)
    settings = actuators(panhard_rod_mode='length', panhard_rod_length_rate_limit_m_per_s=0.2,
                         panhard_rod_time_constant_s=0.03, command_timeout_s=10.0)
    session = SimulationSession(built, InputLimits(), actuators=settings)
    session.tick(10.0)
    assert offer_message(session, 'panhard_rod_command',
                         command(10.0, 'panhard_rod', position=[0.03]), None, 10.0) is None
    y_s, v_s, extension = [], [], []
    for k in range(1, 401):
        session.tick(10.0 + k * STEP_S)
        y = session.outputs()
        y_s.append(y['sprung_y_m'])
        v_s.append(y['sprung_vy_m_per_s'])
        extension.append(y['panhard_rod_extension_m'])
        if kind == 'nonlinear':
            g = built.model.geometry
            distance = np.hypot(*np.subtract(point_on(g, y, 'sprung', g.rod_body_joint),
                                             point_on(g, y, 'unsprung', g.rod_axle_joint)))
            assert distance == pytest.approx(BUS.rod_length_m + y['panhard_rod_extension_m'],
                                             abs=1e-12)
    extension = np.array(extension)
    assert extension[-1] == pytest.approx(0.03, rel=1e-3)
    assert np.diff(extension).max() <= 0.2 * STEP_S * (1 + 1e-12)   # the rate limit
    rate = np.gradient(np.array(y_s), STEP_S)
    peak = np.abs(v_s).max()
    assert peak > 0.05   # the body moved with the rod
    np.testing.assert_allclose(v_s[5:-5], rate[5:-5], atol=0.02 * peak)
