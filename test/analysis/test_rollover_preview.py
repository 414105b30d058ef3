"""The look-ahead rollover warning against the linear models run ahead step by step."""

import doctest
import math

import numpy as np
import panhard_ros
from panhard_ros.analysis import rollover_preview
from panhard_ros.analysis.rollover_preview import (
    predictions_along,
    RolloverPreview,
    wheel_pairs,
)
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.roll_plane import LATERAL_ACCELERATION, RollPlaneModel
from panhard_ros.physics.stepping import Stepper
import pytest

DT = 1e-3


@pytest.fixture(scope='module')
def bus():
    vehicle = panhard_ros.load_vehicle('highway_bus')
    return RollPlaneModel(vehicle.parameters, vehicle.options)


@pytest.fixture(scope='module')
def truck():
    return FullVehicleModel(panhard_ros.load_vehicle('three_axle_truck_load_b').parameters)


def run_ahead(model, x0, u, du, seconds):
    """Tyre forces of the model stepped at 1 ms under u + t du (the node's own stepper)."""
    system = model.system
    stepper = Stepper(system.discretize(DT, 'foh'), x0, u)
    steps = int(round(seconds / DT))
    rows = u + np.arange(1, steps + 1)[:, None] * DT * du
    states = [stepper.state_and_input.copy()]
    for row in rows:
        stepper.advance(row[None, :])
        states.append(stepper.state_and_input.copy())
    return np.array([system.output_of(z) for z in states])


def lateral_ramp(model, rate):
    nu = len(model.input_names)
    u, du = np.zeros(nu), np.zeros(nu)
    du[model.input_names.index('lateral_acceleration_m_per_s2')] = rate
    return u, du


@pytest.mark.parametrize('which', ['bus', 'truck'])
def test_the_preview_is_the_model_run_ahead_under_a_ramp(which, request):
    model = request.getfixturevalue(which)
    u, du = lateral_ramp(model, 3.0)
    u[0] = 0.01    # the left front road 10 mm up, held
    x0 = model.static_state(np.zeros_like(u))
    preview = RolloverPreview(model.system, horizon_s=1.0, points=20)
    forces = preview.tyre_forces(x0, u, du)
    y = run_ahead(model, x0, u, du, 1.0)
    names = model.system.output_names
    expected = y[::50][:, [names.index(w) for w in preview.wheels]]
    scale = np.abs(expected).max()
    # The first-order hold is exact for inputs linear in time, at 50 ms as at 1 ms.
    assert np.abs(forces - expected).max() < 1e-9 * scale


def test_a_steady_ramp_lifts_the_inner_wheel_when_the_model_does(bus):
    u, du = lateral_ramp(bus, 2.0)
    x0 = bus.static_state(u)
    p = RolloverPreview(bus.system, horizon_s=6.0, points=600)(x0, u, du)
    y = run_ahead(bus, x0, u, du, 6.0)
    left = y[:, bus.system.output_names.index('tyre_left')]
    k = int(np.flatnonzero(left <= 0)[0])
    lifted_s = (k - 1 + left[k - 1] / (left[k - 1] - left[k])) * DT
    # A left turn (a_y > 0) unloads the left tyres; linear interpolation over 10 ms points.
    assert p.first_wheel == 'tyre_left' and p.predicted_ltr[0] == 1.0
    assert p.time_to_lift_s == pytest.approx(lifted_s, abs=1e-4)


def test_along_a_ramp_every_tick_predicts_the_same_lift(bus):
    u, du = lateral_ramp(bus, 2.0)
    x0 = bus.static_state(u)
    system = bus.system
    stepper = Stepper(system.discretize(DT, 'foh'), x0, u)
    rows = u + np.arange(0, 4001)[:, None] * DT * du
    states = [x0]
    for row in rows[1:]:
        states.append(stepper.advance(row[None, :]).copy())
    preview = RolloverPreview(system, horizon_s=2.0, points=40)
    lift_s = RolloverPreview(system, horizon_s=6.0, points=6000)(x0, u, du).time_to_lift_s
    times, predicted = predictions_along(preview, states, rows, DT, 10, LATERAL_ACCELERATION)
    seen = np.isfinite(predicted)
    assert times[seen][0] == pytest.approx(lift_s - 2.0, abs=0.011)
    np.testing.assert_allclose(predicted[seen], lift_s, atol=2e-3)
    _, held = predictions_along(preview, states, rows, DT, 10)
    assert np.isinf(held[times < lift_s - 0.5]).all()   # held, the ramp's future is unseen


def test_held_inputs_below_the_limit_predict_no_lift_and_mirror(bus):
    u, _ = lateral_ramp(bus, 0.0)
    u[LATERAL_ACCELERATION] = 3.0
    x0 = bus.static_state(np.zeros_like(u))
    preview = RolloverPreview(bus.system, horizon_s=2.0, points=40)
    left_turn = preview(x0, u)
    assert left_turn.time_to_lift_s == math.inf and left_turn.first_wheel is None
    assert 0 < left_turn.predicted_ltr[0] < 1
    # The step into the turn overshoots: the peak is above the LTR it settles at.
    settled = preview.tyre_forces(bus.static_state(u), u)[-1]
    assert left_turn.predicted_ltr[0] > (settled[1] - settled[0]) / settled.sum()
    u[LATERAL_ACCELERATION] = -3.0
    right_turn = preview(x0, u)
    assert right_turn.predicted_ltr[0] == pytest.approx(-left_turn.predicted_ltr[0], rel=1e-9)


def test_a_wheel_off_the_road_now_lifts_at_zero(bus):
    u, _ = lateral_ramp(bus, 0.0)
    u[LATERAL_ACCELERATION] = -12.0
    p = RolloverPreview(bus.system, horizon_s=0.5, points=5)(bus.static_state(u), u)
    assert p.time_to_lift_s == 0.0 and p.first_wheel == 'tyre_right'


def test_the_truck_names_each_axle_and_the_wheel_that_lifts_first(truck):
    assert [a for a, _, _ in wheel_pairs(truck.system.output_names)] == ['front', 'rear1',
                                                                         'rear2']
    u, du = lateral_ramp(truck, 1.5)
    x0 = truck.static_state(u)
    preview = RolloverPreview(truck.system, horizon_s=8.0, points=800)
    p = preview(x0, u, du)
    assert len(p.predicted_ltr) == 3 and p.first_wheel.endswith('_tyre_left')
    forces = p.tyre_force_n
    first = preview.wheels.index(p.first_wheel)
    j = int(np.searchsorted(p.time_s, p.time_to_lift_s))
    assert forces[j, first] <= 0 and (forces[j - 1] > 0).all()


def test_bad_settings_and_inputs_name_the_value(bus):
    with pytest.raises(ValueError, match=r'horizon_s = 0\.0'):
        RolloverPreview(bus.system, horizon_s=0.0, points=10)
    with pytest.raises(ValueError, match='points = 0'):
        RolloverPreview(bus.system, horizon_s=1.0, points=0)
    preview = RolloverPreview(bus.system, horizon_s=1.0, points=2)
    with pytest.raises(ValueError, match='expected 10, 10 and 10'):
        preview(np.zeros(10), np.zeros(5))
    with pytest.raises(ValueError, match='no tyre outputs'):
        wheel_pairs(['sprung_y_m'])


def test_the_docstring_example_runs():
    failed, _ = doctest.testmod(rollover_preview, optionflags=doctest.ELLIPSIS)
    assert failed == 0


def _nonlinear_ramp_lift(model, u, rate_index, rate, seconds):
    """Return when the nonlinear model's first wheel lifts under a ramp from rest (1 ms)."""
    from panhard_ros.physics.nonlinear import NonlinearDiscretisation, RecordRunner
    t = np.arange(int(round(seconds / DT)) + 1) * DT
    rows = np.repeat(u[None, :], len(t), axis=0)
    rows[:, rate_index] += rate * t
    runner = RecordRunner(NonlinearDiscretisation(model, DT, 'foh'))
    x = runner.run(model.static_state(rows[0]), rows)
    names = [n for n in model.system.output_names if n.endswith('_in_contact')]
    contact = model.system.output(x, rows, names)
    k = int(np.flatnonzero((contact == 0.0).any(axis=1))[0])
    return t[k], names[int(np.argmax(contact[k] == 0.0))]


@pytest.mark.parametrize('which', ['bus', 'truck'])
def test_the_nonlinear_look_ahead_predicts_the_nonlinear_models_own_lift(which):
    """Issue 25 item 5: the model run ahead at 10 ms from rest under a ramp, against 1 ms."""
    from panhard_ros.analysis.rollover_preview import NonlinearRolloverPreview
    from panhard_ros.physics.full_vehicle_nonlinear import NonlinearFullVehicleModel
    from panhard_ros.physics.nonlinear import NonlinearRollPlaneModel
    if which == 'bus':
        model = NonlinearRollPlaneModel(panhard_ros.load_vehicle('highway_bus').parameters)
        index, rate = LATERAL_ACCELERATION, 2.0
    else:
        model = NonlinearFullVehicleModel(
            panhard_ros.load_vehicle('three_axle_truck_load_b').parameters)
        index, rate = model.input_names.index('lateral_acceleration_m_per_s2'), 1.0
    u = np.zeros(model.n_inputs)
    du = np.zeros(model.n_inputs)
    du[index] = rate
    preview = NonlinearRolloverPreview(model, horizon_s=6.0, points=60)
    assert preview.step_s == pytest.approx(0.01)
    p = preview(model.static_state(u), u, du)
    lift_s, contact = _nonlinear_ramp_lift(model, u, index, rate, 6.0)
    assert p.time_to_lift_s == pytest.approx(lift_s, abs=0.003)
    # The same wheel (the tandem's two lift together: either of them).
    wheel = p.first_wheel.replace('_tyre_', '_')
    same = {'rear1_left', 'rear2_left'} if which == 'truck' else {wheel}
    assert wheel in same and contact[:-len('_in_contact')] in same
    assert p.tyre_force_n.shape == (61, len(preview.wheels)) and p.tyre_force_n.min() >= 0.0
    assert all(ltr == pytest.approx(1.0) for ltr in p.predicted_ltr)   # lifted: all on the right
    # Held, from rest, nothing lifts.
    held = preview(model.static_state(u), u)
    assert held.time_to_lift_s == math.inf and held.first_wheel is None


@pytest.mark.parametrize('pattern', ['I', 'III', 'V'])
def test_the_seeds_load_a_pothole_cases_raise_no_warning(pattern):
    """
    Issue 25 item 5: the nonlinear truck with load A over each of the seeds' potholes.

    Neither warning of sim_node's rollover status: no |LTR| past the threshold, and from every
    look-ahead (sim_node's: 2 s, 40 points, every 0.1 s, the inputs extrapolated) no wheel lift
    predicted within `rollover.time_to_lift_warning_s` (1 s).
    """
    from panhard_ros.analysis.metrics import LTR_WARNING_THRESHOLD
    from panhard_ros.analysis.rollover_preview import NonlinearRolloverPreview
    from panhard_ros.excitation.potholes import seed_pothole_inputs, SEED_POTHOLES
    truck = panhard_ros.load_vehicle('three_axle_truck_load_a')
    for case in SEED_POTHOLES:
        t = np.arange(15001) * DT
        u = seed_pothole_inputs(truck.parameters, pattern, case, t)
        run = panhard_ros.simulate(truck, u, model='nonlinear')
        assert np.abs(run['load_transfer_ratio']).max() < LTR_WARNING_THRESHOLD
        preview = NonlinearRolloverPreview(run.model.model, 2.0, 40)
        lateral = run.model.lateral_input
        times, lift_s = predictions_along(preview, run.states[10000:], run.inputs[10000:], DT,
                                          100, lateral)
        assert len(times) == 50 and np.all(lift_s - times >= 1.0), case
        assert run.figures()['min_tyre_force_front_left_n'] > 0.0
