"""Driving a engine.session.SimulationSession in tests: messages as objects, ticks to a time."""

from types import SimpleNamespace


def stamp(t):
    """Return a builtin_interfaces/Time-like stamp of t seconds."""
    sec = int(t)
    return SimpleNamespace(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def road(t, left, right=0.0):
    """Return a road_profile JointState-like message without rates."""
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)), name=['left', 'right'],
                           position=[left, right], velocity=[])


def accel(t, a_y):
    """Return a lateral_acceleration AccelStamped-like message."""
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)),
                           accel=SimpleNamespace(linear=SimpleNamespace(y=a_y)))


def command(t, name, effort=(), position=()):
    """Return an actuator command JointState-like message."""
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp(t)), name=[name],
                           effort=list(effort), position=list(position), velocity=[])


def run_to(session, end_s):
    """Tick by 0.1 s (within max_substeps) up to `end_s`."""
    t = session.sim.time_s
    while t < end_s - 1e-9:
        t = min(t + 0.1, end_s)
        session.tick(t)
