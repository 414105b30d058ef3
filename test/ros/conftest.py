"""Fixtures of the ROS tests: a sim_node driven on /clock by a test node (see harness.py)."""

from harness import Harness
import pytest


@pytest.fixture
def rig(ros_context):
    """Provide a Harness on its own context, closed after the test."""
    h = Harness(ros_context)
    yield h
    h.close()
