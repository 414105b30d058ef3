"""The `main` of both nodes: spin until a signal (or done), exit 0; or 2 on bad parameters."""

import sys

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from ..model.parameters import ParameterError


def run_node(name, make_node, args=None, errors=(), done=None):
    """
    Create a node with `make_node()` and spin it; return the process exit code.

    Bad parameters (ParameterError, rclpy's ParameterException and `errors`) print a message
    naming them and give 2; SIGINT/SIGTERM, or `done(node)` becoming true, give a clean 0.
    """
    rclpy.init(args=args)
    node = None
    try:
        executor = SingleThreadedExecutor()
        node = make_node()
        executor.add_node(node)
        while rclpy.ok() and not (done is not None and done(node)):
            executor.spin_once(timeout_sec=0.1)
    except (ParameterError, ParameterException, *errors) as exc:
        print(f'{name}: invalid parameters: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if rclpy.ok():
            raise
        # A signal shut the context down while the node was starting: that is a clean stop.
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
