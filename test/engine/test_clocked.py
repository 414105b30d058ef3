"""Stepping to a clock from timestamped samples."""

import numpy as np
from panhard_ros.engine.clocked import (
    ClockedSimulation,
    inputs_on_grid,
    ns_to_s,
    s_to_ns,
    SampleTrack,
)
from panhard_ros.physics.parameters import VehicleParameters
from panhard_ros.physics.roll_plane import RollPlaneModel
from panhard_ros.physics.stepping import discrete_model, Stepper
import pytest


def make(max_substeps=1000):
    model = RollPlaneModel(VehicleParameters())
    stepper = Stepper(discrete_model(model, 1e-3), model.static_state())
    return model, ClockedSimulation(stepper, 10.0, max_substeps)


def test_track_interpolates_holds_and_rests():
    track = SampleTrack(1)
    assert track.value(0.0)[0][0] == 0.0
    track.add(1.0, [2.0])
    track.add(2.0, [4.0])
    assert track.value(0.5)[0][0] == 0.0          # before the first sample: rest
    value, slope = track.value(1.25)
    assert value[0] == pytest.approx(2.5) and slope[0] == pytest.approx(2.0)
    assert track.value(5.0)[0][0] == 4.0 and track.value(5.0)[1][0] == 0.0
    with pytest.raises(ValueError, match='precedes'):
        track.add(1.5, [0.0])


def test_advance_keeps_the_clock_not_the_ticks():
    _, sim = make()
    assert sim.advance_to(10.0105) == 10
    assert sim.time_s == pytest.approx(10.010)
    assert sim.advance_to(10.0105) == 0
    assert sim.advance_to(10.0500) == 40
    assert sim.steps_total == 50


def test_step_times_stay_on_the_grid_over_long_runs():
    _, sim = make(max_substeps=10**7)
    sim.advance_to(10.0 + 500.0)
    assert sim.steps_total == 500_000
    assert sim.time_s == 10.0 + 500_000 * 1e-3
    assert sim.advance_to(10.0 + 500.0) == 0 and sim.advance_to(10.0 + 500.001) == 1


def test_the_grid_at_wall_clock_times_is_the_stamps_to_the_nanosecond():
    """At 1.8e9 s a float resolves 0.24 us: the grid is kept in ns and read as stamps are."""
    _, sim = make(max_substeps=10**6)
    start_s = 1.797e9 + 0.123456789
    sim.time_s = start_s
    origin_ns = s_to_ns(start_s)
    assert ns_to_s(origin_ns) == start_s and sim.time_ns == origin_ns
    sim.advance_to(start_s + 2.5)
    assert sim.time_ns == origin_ns + 2500 * 10**6
    # A stamp of time_ns (sec, nanosec) read back as a node reads stamps: the same float.
    sec, nanosec = divmod(sim.time_ns, 10**9)
    assert sim.time_s == sec + nanosec * 1e-9
    # The same grid from a later origin (the replay starts at the first published state):
    # in ns it is the same times; in float seconds (t0 + k dt) it is not, at this magnitude.
    later_ns = origin_ns + 10 * 10**6
    k = np.arange(0, 2491, dtype=np.int64)
    from_later = ns_to_s(later_ns + k * 10**6)
    from_origin = [ns_to_s(origin_ns + (10 + int(j)) * 10**6) for j in k]
    np.testing.assert_array_equal(from_later, from_origin)
    floats = ns_to_s(later_ns) + k * 1e-3
    assert np.any(floats != from_later)


def test_substep_cap_skips_and_counts():
    _, sim = make(max_substeps=20)
    sim.advance_to(10.1)
    assert sim.steps_total == 20 and sim.steps_skipped == 80 and sim.overruns == 1
    assert sim.time_s == pytest.approx(10.1)


def test_advance_equals_stepping_each_step_with_its_inputs():
    """advance_to (lifted steps, inputs per step) is the plain step loop, to rounding."""
    _, sim = make(max_substeps=100000)
    _, reference = make()
    rng = np.random.default_rng(5)
    for t in 10.0 + np.cumsum(rng.uniform(0.002, 0.02, 200)):
        values = rng.normal(size=5) * [0.01, 0.01, 0.1, 0.1, 0.0]
        lateral = rng.normal(size=1)
        for each in (sim, reference):   # the reference's tracks, never advanced, keep them all
            each.road.add(t, values)
            each.lateral.add(t, lateral)
    steps = 0
    x = reference.stepper
    for now in 10.0 + np.cumsum(rng.uniform(0.0, 0.05, 60)):
        taken = sim.advance_to(now)
        for _ in range(taken):
            steps += 1
            x.step(reference.inputs_at(ns_to_s(10 * 10**9 + steps * 10**6)))
        # On the grid in integer ns, not a sum of steps.
        assert sim.time_ns == 10 * 10**9 + steps * 10**6
        assert sim.time_s == ns_to_s(sim.time_ns)
        np.testing.assert_allclose(sim.stepper.x, x.x, rtol=0,
                                   atol=1e-12 * np.max(np.abs(x.x)))
        np.testing.assert_array_equal(sim.stepper.u, x.u)


def test_track_forgets_only_what_no_later_time_uses():
    track, whole = SampleTrack(1), SampleTrack(1)
    for t, v in ((1.0, 2.0), (2.0, 4.0), (3.0, 1.0), (4.0, 0.0)):
        track.add(t, [v])
        whole.add(t, [v])
    track.forget_before(2.5)
    assert len(track) == 3          # the sample at 2.0 starts the segment 2.5 lies in
    times = [2.5, 2.75, 3.0, 3.5, 4.0, 9.0]
    assert track.along(times) == whole.along(times)
    assert track.held(2.5) == whole.held(2.5) == (2.0, (4.0,))
    track.forget_before(9.0)
    assert len(track) == 1 and track.value(9.0) == whole.value(9.0)


def test_a_stream_sent_far_ahead_loses_no_sample():
    """
    Samples at 1 kHz sent 2 s ahead of the clock: the run is the one on the whole record.

    The tracks drop a sample only once the simulation has passed it, so what the input
    checks accept (input.max_age_s ahead) is all kept, and no more than that.
    """
    _, sim = make(max_substeps=10**6)
    _, reference = make()
    rng = np.random.default_rng(8)
    times = 10.0 + np.arange(4000) * 1e-3
    road = rng.normal(size=(4000, 5)) * [0.01, 0.01, 0.0, 0.0, 0.0]
    lateral = rng.normal(size=(4000, 1))
    reference.road.extend(times, road)
    reference.lateral.extend(times, lateral)
    grid = [ns_to_s(10 * 10**9 + k * 10**6) for k in range(1, 2001)]
    expected = np.array(reference._input_rows(grid))
    sent, rows = 0, []
    for k, now in enumerate(grid):
        ahead = np.searchsorted(times, now + 2.0, side='right')
        sim.road.extend(times[sent:ahead], road[sent:ahead])
        sim.lateral.extend(times[sent:ahead], lateral[sent:ahead])
        sent = ahead
        assert sim.advance_to(now) == 1
        rows.append(sim._input_rows([now])[0])
        assert len(sim.road) <= 2002 and len(sim.lateral) <= 2002
    np.testing.assert_array_equal(rows, expected)


def test_track_rejects_a_sample_of_the_wrong_width():
    with pytest.raises(ValueError, match='expected 5'):
        SampleTrack(5).add(1.0, [0.0, 0.0])


def test_road_rate_from_slope_when_not_given():
    _, sim = make()
    sim.road.add(10.0, [0.0, 0.0, 0.0, 0.0, 0.0])
    sim.road.add(10.1, [0.01, -0.02, 0.0, 0.0, 0.0])
    u = sim.inputs_at(10.05)
    np.testing.assert_allclose(u[:4], [0.005, -0.01, 0.1, -0.2])
    sim.road.add(10.2, [0.01, -0.02, 0.5, 0.6, 1.0])
    u = sim.inputs_at(10.3)
    np.testing.assert_allclose(u[:4], [0.01, -0.02, 0.5, 0.6])


def test_steady_input_settles_to_the_static_state():
    model, sim = make(max_substeps=20000)
    sim.lateral.add(10.0, [2.943])
    sim.advance_to(25.0)
    # After 15 s the slowest mode (roll, zeta omega = 0.62 1/s) has decayed to 1e-4 of the step.
    target = model.static_state([0, 0, 0, 0, 2.943])
    n = model.n_coordinates
    np.testing.assert_allclose(sim.stepper.x[:n], target[:n], rtol=0, atol=2e-4 * target[1])
    assert np.abs(sim.stepper.x[n:]).max() < 1e-4


def test_inputs_on_grid_equal_the_stepper_inputs_sample_for_sample():
    """The replay's vectorised inputs and the node's per-step inputs are the same rule."""
    _, sim = make()
    rng = np.random.default_rng(3)
    road_t = 10.0 + np.cumsum(rng.uniform(0.005, 0.03, 40))
    road_v = rng.normal(size=(40, 5)) * [0.01, 0.01, 0.1, 0.1, 0.0]
    road_v[20:, 4] = 1.0   # rates given from the 21st sample on
    lat_t = 10.0 + np.cumsum(rng.uniform(0.005, 0.03, 30))
    lat_v = rng.normal(size=(30, 1))
    for t, v in zip(road_t, road_v):
        sim.road.add(t, v)
    for t, v in zip(lat_t, lat_v):
        sim.lateral.add(t, v)
    grid = np.concatenate([np.linspace(9.9, 11.5, 2001), road_t, lat_t])
    vectorised = inputs_on_grid(grid, road_t, road_v, lat_t, lat_v)
    stepwise = np.array([sim.inputs_at(t) for t in grid])
    np.testing.assert_allclose(vectorised, stepwise, rtol=0, atol=1e-15)


def test_a_batch_of_step_times_gets_the_inputs_of_each_time_alone():
    """SampleTrack.along (one pass, a slope per segment) equals value() bit for bit."""
    _, sim = make()
    rng = np.random.default_rng(5)
    road_t = 10.0 + np.cumsum(rng.uniform(0.0005, 0.02, 60))
    road_v = rng.normal(size=(60, 5))
    road_v[:, 4] = road_v[:, 4] > 0.0   # rates given in some samples
    for t, v in zip(road_t, road_v):
        sim.road.add(t, v)
    # Before the first sample, on samples, several steps per segment, segments skipped, held.
    grid = np.sort(np.concatenate([np.arange(9.99, 10.8, 1e-3), road_t[::3]]))
    assert sim.road.along(grid) == [sim.road.value(t) for t in grid]
    lateral = sim.lateral.along(grid[:5])
    assert lateral == [((0.0,), (0.0,))] * 5    # no sample yet: rest
    rows = sim._input_rows(grid)
    assert rows == [tuple(sim.inputs_at(t)) for t in grid]
    np.testing.assert_allclose(rows, inputs_on_grid(grid, road_t, road_v, [], []), rtol=0,
                               atol=1e-15)


def test_the_latest_slope_outlives_the_samples_it_was_taken_from():
    track = SampleTrack(2)
    assert track.latest_slope() == (0.0, 0.0)
    track.add(1.0, (1.0, 2.0))
    assert track.latest_slope() == (0.0, 0.0)
    track.add(1.5, (2.0, 1.0))
    track.forget_before(1.5)   # the sample at 1.0 is not needed from 1.5 on
    assert len(track) == 1 and track.latest_slope() == (2.0, -2.0)
    track.add(1.5, (3.0, 1.0))   # the latest replaced: against the one before it still
    assert track.latest_slope() == (4.0, -2.0)
    track.extend([2.0, 2.5], [(3.0, 0.0), (2.0, 0.0)])
    assert track.latest_slope() == (-2.0, 0.0)
    track.clear()
    assert track.latest_slope() == (0.0, 0.0)
