"""
panhard_ros: roll dynamics of Panhard-rod beam-axle vehicles, for ROS 2 and for Python.

The Python API (imported when first used, so that a node's start-up does not pay for it):

- `load_vehicle(name_or_path)`: a shipped vehicle or a parameters file;
- `simulate(vehicle, scenario_or_inputs, ...)`: a `Run` of any model, open or closed loop (a
  full vehicle's: a `FullVehicleRun`);
- `replay(path, ...)`: a `ReplayResult` of an MCAP recording re-simulated; `Replay` for its
  chunked form.
"""

_API = {
    'load_vehicle': 'simulation', 'simulate': 'simulation', 'Vehicle': 'simulation',
    'Run': 'run', 'FullVehicleRun': 'run', 'replay': 'replay_engine', 'Replay': 'replay_engine',
    'ReplayResult': 'replay_engine', 'ReplayError': 'replay_engine',
}
__all__ = sorted(_API)


def __getattr__(name):
    """Import the API's names on first use (PEP 562)."""
    if name in _API:
        import importlib
        value = getattr(importlib.import_module(f'.{_API[name]}', __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


def __dir__():
    """List the API beside the module's own names."""
    return sorted(set(globals()) | set(__all__))
