"""
A node's start held while a nonlinear model's kernel compiles, its services answering meanwhile.

sim_node's first nonlinear run on a machine compiles the model's kernel (`physics.kernels`: the
full vehicle's takes about 35 s on a 2-core host). StartingUp compiles it on another thread, says
so in the log at once and on /diagnostics ("starting: compiling ...") until it is done, then
starts the simulation on the executor's thread; the node's parameter services answer all along.
"""

import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus

from .diagnostics import simulation_report

POLL_PERIOD_S = 0.1


class StartingUp:
    """Compile `kernel` on a thread, publish "starting" on /diagnostics, then call `start()`."""

    def __init__(self, node, kernel, start, diagnostics, diagnostics_period_s):
        self.node = node
        self._diagnostics = diagnostics   # the /diagnostics publisher
        self.kernel = kernel
        self._start = start
        self._error = None
        self._since = time.monotonic()
        node.get_logger().info(
            f'preparing {kernel.description}: compiling it, about {kernel.first_compile_s:.0f} s '
            f'on a 2-core host (once: numba caches it in {kernel.cache_directory()}; '
            '`ros2 run panhard_ros prepare` does it ahead); the simulation starts when it is '
            'done, the parameter services answer meanwhile')
        self._thread = threading.Thread(target=self._compile, name='sim_node_compile',
                                        daemon=True)
        self._thread.start()
        self._timers = [node.create_timer(POLL_PERIOD_S, self._poll),
                        node.create_timer(diagnostics_period_s, self.publish_diagnostics)]
        self.publish_diagnostics()

    @property
    def doing(self) -> str:
        """Say what the node is doing while it starts."""
        return (f'starting: compiling {self.kernel.description} (about '
                f'{self.kernel.first_compile_s:.0f} s on a 2-core host; '
                f'{time.monotonic() - self._since:.0f} s so far)')

    def _compile(self):
        try:
            self.kernel.build()
        except Exception as exc:   # noqa: B902 - any error stops the start: raised on the executor
            self._error = exc

    def _poll(self):
        if self._thread.is_alive():
            return
        for timer in self._timers:
            self.node.destroy_timer(timer)
        self._timers = []
        if self._error is not None:
            raise self._error
        self.node.get_logger().info(f'{self.kernel.description}: compiled in '
                                    f'{time.monotonic() - self._since:.1f} s')
        self._start()

    def publish_diagnostics(self):
        """Publish the node's simulation status as "starting: compiling ..."."""
        node = self.node
        self._diagnostics.publish(simulation_report(
            node, node.get_clock().now().nanoseconds * 1e-9, DiagnosticStatus.OK, self.doing,
            [('starting', 'compiling'), ('kernel', self.kernel.name),
             ('compile_elapsed_s', time.monotonic() - self._since),
             ('kernel_cache', self.kernel.cache_directory())]))
