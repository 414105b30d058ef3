"""Whole-record simulation: modal filtering against the step loop, chunking and outputs."""

import numpy as np
from panhard_ros.physics.parameters import ModelOptions, VehicleParameters
from panhard_ros.physics.roll_plane import full_inputs, N_INPUTS, RollPlaneModel
from panhard_ros.physics.stepping import (
    discrete_model,
    first_order_recursion,
    ModalFilter,
    outputs,
    simulate,
    Stepper,
)
import pytest
from scipy.signal import lfilter


@pytest.mark.parametrize('dof', [5, 9])
def test_modal_filter_equals_step_loop(dof):
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=dof))
    dt = 1e-3
    rng = np.random.default_rng(0)
    u = np.cumsum(rng.normal(size=(5000, 5)) * [1e-4, 1e-4, 1e-3, 1e-3, 0.05], axis=0)
    d = discrete_model(model, dt)
    x0 = model.static_state(u[0])
    stepper = Stepper(d, x0, u[0])
    loop = np.array([x0] + [stepper.step(row).copy() for row in u[1:]])
    modal = ModalFilter(d).run(x0, u)
    assert np.max(np.abs(modal - loop)) <= 1e-9 * np.max(np.abs(loop))


@pytest.mark.parametrize('dof, hold', [(5, 'foh'), (9, 'foh'), (5, 'zoh')])
def test_advance_equals_step_loop(dof, hold):
    """The lifted product (in runs of LIFT_MAX_STEPS) equals single steps, to rounding."""
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=dof))
    d = discrete_model(model, 1e-3, hold)
    rng = np.random.default_rng(1)
    u = full_inputs(np.cumsum(rng.normal(size=(400, 5)) * [1e-4, 1e-4, 1e-3, 1e-3, 0.05],
                              axis=0))
    x0 = model.static_state(u[0])
    single, lifted, rows = (Stepper(d, x0, u[0]) for _ in range(3))
    k = 1
    for n in (1, 2, 10, 11, 64, 65, 150, 96):
        for row in u[k:k + n]:
            single.step(row)
        lifted.advance(u[k:k + n])
        rows.advance([tuple(row) for row in u[k:k + n]])   # the node's tuples of floats
        k += n
        scale = np.max(np.abs(single.x))
        for stepper in (lifted, rows):
            np.testing.assert_allclose(stepper.x, single.x, rtol=0, atol=1e-12 * scale)
            np.testing.assert_array_equal(stepper.u, single.u)
        np.testing.assert_array_equal(rows.state_and_input[-N_INPUTS:], single.u)


def test_ticks_at_once_and_sampled_at_tick_ends_are_the_steps_tick_by_tick():
    """`advance_ticks` and samples at run ends give `advance`'s bits, the outputs too."""
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=5))
    d = discrete_model(model, 1e-3)
    rng = np.random.default_rng(3)
    u = full_inputs(np.cumsum(rng.normal(size=(700, 5)) * [1e-4, 1e-4, 1e-3, 1e-3, 0.05],
                              axis=0))
    counts = np.array([10, 10, 0, 3, 64, 65, 130, 10, 1, 200, 10])
    x0 = model.static_state(u[0])
    by_tick, at_once, sampled = (Stepper(d, x0, u[0]) for _ in range(3))
    states, y = at_once.advance_ticks(u[1:1 + counts.sum()], counts, model.system)
    k = 1
    for j, n in enumerate(counts):
        by_tick.advance(u[k:k + n])
        if n:
            # A sample at the tick's end and at each run's: taken on the way (no second stepper).
            rows = sorted({n - 1, *range(Stepper.LIFT_MAX_STEPS - 1, n, Stepper.LIFT_MAX_STEPS)})
            samples = sampled.advance_sampled(u[k:k + n], rows)
            np.testing.assert_array_equal(samples[-1], by_tick.state_and_input)
        k += n
        np.testing.assert_array_equal(states[j], by_tick.state_and_input)
        np.testing.assert_array_equal(y[j], by_tick.output_vector(model.system))
        np.testing.assert_array_equal(sampled.state_and_input, by_tick.state_and_input)


def test_cache_blocks_join_without_a_seam():
    """The internal blocks (CHUNK samples) carry the modal state exactly: any block size agrees."""
    model = RollPlaneModel(VehicleParameters(), ModelOptions(dof=9))
    d = discrete_model(model, 1e-3)
    rng = np.random.default_rng(2)
    u = np.cumsum(rng.normal(size=(3000, 5)) * [1e-4, 1e-4, 1e-3, 1e-3, 0.05], axis=0)
    x0 = model.static_state(u[0])
    whole = ModalFilter(d).run(x0, u)
    small = ModalFilter(d)
    small.CHUNK = 7
    np.testing.assert_allclose(small.run(x0, u), whole, rtol=0, atol=1e-12 * np.abs(whole).max())


def test_chunks_chain_to_the_whole_run():
    model = RollPlaneModel(VehicleParameters())
    dt = 1e-3
    t = np.arange(0, 6, dt)
    u = np.zeros((len(t), 5))
    u[:, 4] = 3 * np.sin(2 * np.pi * 0.6 * t)
    whole = simulate(model, u, dt)
    mf = ModalFilter(discrete_model(model, dt))
    first = mf.run(whole[0], u[:2500])
    second = mf.run(first[-1], u[2499:])
    np.testing.assert_allclose(np.vstack([first, second[1:]]), whole, rtol=0, atol=1e-12)


def test_outputs_of_a_rest_state_are_the_rest_positions():
    p = VehicleParameters()
    model = RollPlaneModel(p)
    y = outputs(model, model.static_state(), np.zeros(5))
    assert y['sprung_z_m'] == pytest.approx(p.sprung_cg_height_m)
    assert y['unsprung_z_m'] == pytest.approx(p.unsprung_cg_height_m)
    assert y['sprung_y_m'] == 0.0 and y['sprung_roll_rad'] == 0.0


def test_bad_input_shape_is_refused():
    model = RollPlaneModel(VehicleParameters())
    with pytest.raises(ValueError, match=r'inputs have 4 columns: expected 10'):
        ModalFilter(discrete_model(model, 1e-3)).run(model.static_state(), np.zeros((10, 4)))


@pytest.mark.parametrize('lam', [0.9995, 0.999 * np.exp(0.02j), -0.3 + 0.1j])
@pytest.mark.parametrize('n', [1, 2, 4096])
def test_a_modes_recursion_is_lfilters_to_the_bit(lam, n):
    rng = np.random.default_rng(n)
    drive = rng.normal(size=n) + 1j * rng.normal(size=n)
    previous = 0.3 - 0.7j
    expected = lfilter([1.0], [1.0, -lam], drive, zi=[lam * previous])[0]
    assert np.array_equal(first_order_recursion(lam, drive, previous), expected)
    assert len(first_order_recursion(lam, drive[:0], previous)) == 0
