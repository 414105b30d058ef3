"""A full vehicle stepped to a clock from its road and acceleration tracks."""

import numpy as np
from panhard_ros.engine.clocked import track_on_grid
from panhard_ros.engine.wheel_tracks import WheelTracksSimulation
from panhard_ros.physics.full_vehicle import FullVehicleModel
from panhard_ros.physics.full_vehicle_parameters import load_full_vehicle
from panhard_ros.physics.stepping import ModalFilter, TeeStepper
from panhard_ros.resources import config_path
import pytest

DT = 1e-3
T0 = 1000.0   # the clock's origin: a stamp far from zero, as a node's


@pytest.fixture(scope='module')
def truck():
    vehicle = load_full_vehicle(config_path('three_axle_truck_load_b.yaml'))[0]
    return vehicle, FullVehicleModel(vehicle)


def samples(n, width, seed):
    """Return 100 Hz sample times from T0 and smooth rows of `width` values."""
    times = T0 + 0.01 * np.arange(1, n + 1)
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, width)
    return times, 0.01 * np.sin(7.0 * (times[:, None] - T0) + phase)


def run_ticks(sim, duration_s):
    """Tick at 100 Hz for `duration_s`; return the rows the stepper took."""
    for k in range(1, int(round(duration_s / 0.01)) + 1):
        sim.advance_to(T0 + 0.01 * k + 1e-6)
    return np.vstack([rows for kind, rows, *_ in sim.stepper.events if kind == 'rows'])


def grid_of(rows):
    """Return the ends of the steps the rows are the inputs of."""
    return T0 + DT * np.arange(1, len(rows) + 1)


def test_the_road_under_every_wheel_is_each_wheels_interpolant(truck):
    vehicle, model = truck
    wheels = len(vehicle.wheel_names)
    stepper = TeeStepper(model.system.discretize(DT), model.static_state())
    sim = WheelTracksSimulation(stepper, T0, vehicle)
    times, heights = samples(120, wheels, 1)
    sim.road.extend(times, np.column_stack([heights, np.zeros((120, wheels)),
                                            np.zeros(120)]))   # no rates: the slopes
    lat_times, lateral = samples(120, 1, 2)
    sim.lateral.extend(lat_times, 100.0 * lateral)
    rows = run_ticks(sim, 1.0)
    grid = grid_of(rows)
    value, slope = track_on_grid(grid, times, heights)
    assert np.array_equal(rows[:, :wheels], value)
    assert np.array_equal(rows[:, wheels:2 * wheels], slope)
    lateral_value, _ = track_on_grid(grid, lat_times, 100 * lateral)
    assert np.array_equal(rows[:, 2 * wheels], lateral_value[:, 0])
    assert not rows[:, -1].any()   # no longitudinal acceleration given
    # The states are the exact discretisation's over those rows.
    x = ModalFilter(model.system.discretize(DT)).run(model.static_state(),
                                                     np.vstack([np.zeros(len(model.input_names)),
                                                                rows]))
    assert np.abs(sim.stepper.x - x[-1]).max() <= 1e-9 * np.abs(x).max()


def test_the_front_road_reaches_each_axle_its_wheelbase_later(truck):
    vehicle, model = truck
    speed = 60 / 3.6
    stepper = TeeStepper(model.system.discretize(DT), model.static_state())
    sim = WheelTracksSimulation(stepper, T0, vehicle, speed_m_per_s=speed)
    times, tracks = samples(160, 2, 3)
    rates = 0.07 * np.cos(7.0 * (times[:, None] - T0)) * np.array([1.0, -0.5])
    sim.road.extend(times, np.column_stack([tracks, rates, np.ones(160)]))   # with rates
    rows = run_ticks(sim, 1.5)
    grid = grid_of(rows)
    for i, (axle, delay) in enumerate(zip(vehicle.axle_names, vehicle.axle_delays_s(speed))):
        value, _ = track_on_grid(grid - delay, times, np.column_stack([tracks, rates]))
        left = model.input_names.index(f'road_{axle}_left_m')
        rate = model.input_names.index(f'road_rate_{axle}_left_m_per_s')
        assert np.array_equal(rows[:, left], value[:, 0]), axle
        assert np.array_equal(rows[:, rate], value[:, 2]), axle
    # The rear axle needs the road 0.41 s back: those samples are kept, older ones dropped.
    assert sim.road_memory_s == pytest.approx(6.848 / speed)
    kept = list(sim.road._times)
    assert kept[0] <= sim.time_s - sim.road_memory_s < kept[1]


def test_an_overrun_jumps_to_the_clock_as_the_roll_plane_does(truck):
    vehicle, model = truck
    stepper = TeeStepper(model.system.discretize(DT), model.static_state())
    sim = WheelTracksSimulation(stepper, T0, vehicle, max_substeps=5, speed_m_per_s=10.0)
    sim.longitudinal.extend([T0 + 0.001], [(-2.0,)])
    taken = sim.advance_to(T0 + 0.0205)
    assert taken == 5 and sim.overruns == 1 and sim.steps_skipped == 15
    assert sim.time_s == pytest.approx(T0 + 0.020)
    assert sim.inputs_at(sim.time_s)[-1] == -2.0   # braking held from its sample on


@pytest.mark.parametrize('speed', [None, 60 / 3.6])
def test_the_grid_form_is_the_simulations_rows_to_the_bit(truck, speed):
    """wheel_inputs_on_grid (the replay as stamped) gives the rows the clocked steps took."""
    from panhard_ros.engine.wheel_tracks import wheel_inputs_on_grid
    vehicle, model = truck
    stepper = TeeStepper(model.system.discretize(DT), model.static_state())
    sim = WheelTracksSimulation(stepper, T0, vehicle, speed_m_per_s=speed)
    width = 2 * len(vehicle.wheel_names) + 1 if speed is None else 5
    times, values = samples(150, width - 1, 4)
    # Rates given for the first 70 samples only: the slope stands in after them.
    road = np.column_stack([values, (np.arange(150) < 70).astype(float)])
    sim.road.extend(times, road)
    lat_times, lateral = samples(90, 1, 5)
    sim.lateral.extend(lat_times, 100.0 * lateral)
    lon_times, longitudinal = samples(110, 1, 6)
    sim.longitudinal.extend(lon_times, -50.0 * longitudinal)
    rows = run_ticks(sim, 1.4)
    u = wheel_inputs_on_grid(grid_of(rows), vehicle, speed, (times, road),
                             (lat_times, 100.0 * lateral), (lon_times, -50.0 * longitudinal))
    assert np.array_equal(u, rows)
    assert u[:, -1].any() and u[:, -2].any()


def test_the_distance_track_integrates_the_speeds_interpolant_and_inverts_it():
    from panhard_ros.engine.wheel_tracks import DistanceTrack
    track = DistanceTrack(10.0)
    track.extend([1.0, 2.0, 4.0, 5.0, 6.0], [[10.0], [20.0], [20.0], [0.0], [0.0]])
    # Before the first sample the parameter's 10 m/s; a ramp 10 -> 20 m/s: 15 m; 40 m at 20 m/s;
    # a stop from 20 m/s over 1 s: 10 m; standing still.
    for t, d in ((0.5, -5.0), (1.0, 0.0), (1.5, 5.0 + 0.5 * 10.0 * 0.25), (2.0, 15.0),
                 (4.0, 55.0), (4.5, 55.0 + 10.0 - 0.5 * 20.0 * 0.25), (5.0, 65.0), (7.0, 65.0)):
        assert track.distance_at(t) == pytest.approx(d, abs=1e-12), t
        if t <= 5.0:
            assert track.time_at(d) == pytest.approx(t, abs=1e-12), t
    assert track.time_at(65.0) == 5.0   # the first time it got there (then it stood)
    # A later sample at the same stamp replaces the latest, its distance from the one before.
    track.extend([6.0], [[10.0]])
    track.extend([7.0], [[10.0]])
    assert track.distance_at(7.0) == pytest.approx(65.0 + 0.5 * 10.0 + 10.0)
    track.forget_before(4.5)
    assert track.distance_at(4.5) == pytest.approx(55.0 + 10.0 - 0.5 * 20.0 * 0.25)


def test_a_speed_that_changes_moves_the_road_under_each_axle_by_its_distance(truck):
    """At a constant speed the distance path is the delay's; braking, the rear meets it later."""
    vehicle, model = truck
    speed = 60 / 3.6
    rows = {}
    for case in ('constant', 'samples', 'braking'):
        stepper = TeeStepper(model.system.discretize(DT), model.static_state())
        sim = WheelTracksSimulation(stepper, T0, vehicle, speed_m_per_s=speed)
        times, tracks = samples(170, 2, 7)
        sim.road.extend(times, np.column_stack([tracks, np.zeros((170, 2)), np.zeros(170)]))
        if case == 'samples':   # the same speed, given
            sim.speed.extend(times, np.full((170, 1), speed))
        elif case == 'braking':   # from 60 km/h down to 30 km/h over the run
            sim.speed.extend(times, speed * (1.0 - 0.5 * (times - T0)[:, None] / 1.7))
        rows[case] = run_ticks(sim, 1.6)
    np.testing.assert_allclose(rows['samples'], rows['constant'], rtol=0, atol=1e-12)
    rear = model.input_names.index('road_rear2_left_m')
    front = model.input_names.index('road_front_left_m')
    assert np.array_equal(rows['braking'][:, front], rows['constant'][:, front])
    # Where the rear axle meets a given road height: later when braking (it travels slower).
    grid = grid_of(rows['braking'])
    k = np.argmax(np.abs(rows['braking'][:, rear] - rows['constant'][:, rear]))
    assert abs(rows['braking'][k, rear] - rows['constant'][k, rear]) > 1e-4
    assert grid[-1] > T0 + 1.5


def test_the_grid_form_follows_the_speed_samples_to_the_bit(truck):
    from panhard_ros.engine.wheel_tracks import wheel_inputs_on_grid
    vehicle, model = truck
    speed = 60 / 3.6
    stepper = TeeStepper(model.system.discretize(DT), model.static_state())
    sim = WheelTracksSimulation(stepper, T0, vehicle, speed_m_per_s=speed)
    times, tracks = samples(160, 4, 8)
    road = np.column_stack([tracks, np.ones(160)])
    sim.road.extend(times, road)
    speeds = speed * (1.0 + 0.3 * np.sin(3.0 * (times - T0)))[:, None]
    sim.speed.extend(times, speeds)
    rows = run_ticks(sim, 1.5)
    u = wheel_inputs_on_grid(grid_of(rows), vehicle, speed, (times, road), (times[:0], []),
                             (times[:0], []), speed=(times, speeds))
    assert np.array_equal(u, rows)
