"""
The nonlinear models' compiled kernels: which one a model needs, whether it is cached, compiling.

Numba compiles a kernel on its first use on a machine and caches it (beside its source, or in
NUMBA_CACHE_DIR): later processes load it in about a second. The first compile is long, the full
vehicle's most of all (`first_compile_s`, measured on a 2-core host: doc/performance.md "The
kernels' first compile"); `prepare` does it ahead of a first run (`panhard-prepare`, and a colcon
build of the package), and sim_node does it while its parameter services answer.
"""

from dataclasses import dataclass
from importlib import import_module
import time
from typing import Callable


@dataclass(frozen=True)
class Kernel:
    """One compiled kernel: its name, what it integrates and the model module that compiles it."""

    name: str
    description: str
    module: str
    # About how long its first compile takes on a 2-core host, s (doc/performance.md).
    first_compile_s: float

    def _kernel_module(self):
        return import_module(f'{__package__}.{self.module}')._kernel()

    def is_cached(self) -> bool:
        """Return True if numba's cache holds this kernel for this machine's processor."""
        from numba.core.registry import cpu_target
        cache = self._kernel_module().advance._cache
        magic = cpu_target.target_context.codegen().magic_tuple()
        try:
            index = cache._cache_file._load_index()
        except (OSError, EOFError, ValueError):
            return False
        return any(key[1] == magic for key in index)

    def cache_directory(self) -> str:
        """Return where numba caches this kernel."""
        return str(self._kernel_module().advance._cache._cache_path)

    def build(self) -> float:
        """Compile this kernel (or load it from the cache); return the seconds it took."""
        start = time.perf_counter()
        import_module(f'{__package__}.{self.module}').compile_integrator()
        return time.perf_counter() - start


KERNELS = (
    Kernel('roll_plane', "the nonlinear roll plane's kernel", 'nonlinear', 5.0),
    Kernel('full_vehicle', "the nonlinear full vehicle's kernel", 'full_vehicle_nonlinear',
           35.0),
)
KERNEL_NAMES = tuple(kernel.name for kernel in KERNELS)


def kernel_named(name: str) -> Kernel:
    """Return the kernel of this name (one of KERNEL_NAMES)."""
    for kernel in KERNELS:
        if kernel.name == name:
            return kernel
    raise ValueError(f'kernel {name!r}: one of {", ".join(KERNEL_NAMES)}')


def kernel_for(kind: str, full_vehicle: bool):
    """Return the kernel a model of this kind (`model.kind`) needs, or None (a linear model)."""
    if kind != 'nonlinear':
        return None
    return kernel_named('full_vehicle' if full_vehicle else 'roll_plane')


def prepare(kernels=KERNELS, report: Callable[[str], None] = print) -> dict:
    """
    Compile each kernel not yet in numba's cache, load the others; return the seconds of each.

    `report` is given a line before each compile (what, about how long) and after it.
    """
    seconds = {}
    for kernel in kernels:
        cached = kernel.is_cached()
        if not cached:
            report(f'compiling {kernel.description} (about {kernel.first_compile_s:.0f} s '
                   f'on a 2-core host, once: cached in {kernel.cache_directory()})')
        seconds[kernel.name] = kernel.build()
        how = 'loaded from the cache' if cached else 'compiled'
        report(f'{kernel.description}: {how} in {seconds[kernel.name]:.1f} s')
    return seconds
