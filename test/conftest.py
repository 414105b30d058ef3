"""Shared test set-up: an isolated ROS domain for this run, and a fresh rclpy context per test."""

import os

import pytest

# Before rclpy is imported anywhere: this run's own DDS domain, discovery on this host only.
os.environ.setdefault('ROS_DOMAIN_ID', str(100 + os.getpid() % 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture
def ros_context():
    """Provide an initialised rclpy Context, shut down after the test."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    yield context
    rclpy.shutdown(context=context)
