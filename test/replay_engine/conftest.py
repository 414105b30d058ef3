"""Fixtures of the replay's tests: each module's recordings replayed once."""

import panhard_ros
import pytest


@pytest.fixture(scope='module')
def replayed(recordings):
    """Return a module's recordings' replays (the defaults), each made once for its tests."""
    made = {}

    def get(kind):
        if kind not in made:
            made[kind] = panhard_ros.replay(recordings[kind])
        return made[kind]
    return get
