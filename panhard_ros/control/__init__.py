"""Controllers designed from the physics library (no ROS): the example anti-roll controller."""
