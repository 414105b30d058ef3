"""
The replay engine: a recording re-simulated as the node ran it and as stamped, without ROS.

`replay(path)` returns a `ReplayResult`; `Replay(path).chunks()` is the chunked form for
recordings larger than memory. `decoding` turns a recording's messages into sample batches and
ticks, `engines` re-runs them, `report` reduces them to figures, spectra, CSV and plots.
"""

from .replayer import Replay, replay, ReplayError, ReplayResult

__all__ = ['Replay', 'replay', 'ReplayError', 'ReplayResult']
