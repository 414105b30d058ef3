"""panhard_ros."""
