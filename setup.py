"""ament_python package setup for panhard_ros."""

from glob import glob
import os
import subprocess
import sys

from setuptools import find_packages, setup
from setuptools.command.develop import develop
from setuptools.command.install import install

package_name = 'panhard_ros'


def prepare_kernels(command, name, path):
    """
    Compile the nonlinear models' kernels into numba's cache beside the installed sources.

    Run after `setup.py install` or `develop` when asked for by name (a colcon build, with or
    without --symlink-install), so that the first `ros2 run` of the install does not compile
    first; not when a wheel is built (pip), whose files land elsewhere. PANHARD_ROS_PREPARE=0
    skips it. A failure (numba missing) is reported and does not fail the install.
    """
    if name not in command.distribution.commands or os.environ.get('PANHARD_ROS_PREPARE') == '0':
        return
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [path, *filter(None, [os.environ.get('PYTHONPATH')])]))
    # From `path`: `-m` puts the working directory first on the module path.
    result = subprocess.run([sys.executable, '-m', package_name + '.cli.prepare'], env=env,
                            cwd=path, check=False)
    if result.returncode != 0:
        print(f'{package_name}: the kernels were not compiled ahead (exit {result.returncode}): '
              'the first nonlinear run compiles its own', file=sys.stderr)


class InstallPreparing(install):
    """`install`, then the kernels compiled in the install."""

    def run(self):
        super().run()
        prepare_kernels(self, 'install', self.install_lib)


class DevelopPreparing(develop):
    """`develop`, then the kernels compiled beside the sources."""

    def run(self):
        super().run()
        prepare_kernels(self, 'develop', os.path.dirname(os.path.abspath(__file__)))


# The ROS 2 Kilted wheels from PyPI, for use outside a ROS installation: pip install '.[ros]'.
ros_wheels = [
    'ros-rclpy',
    'ros-std-msgs',
    'ros-std-srvs',
    'ros-geometry-msgs',
    'ros-nav-msgs',
    'ros-sensor-msgs',
    'ros-diagnostic-msgs',
    'ros-visualization-msgs',
    'ros-rosgraph-msgs',
    'ros-rcl-interfaces',
    'ros-rmw-fastrtps-cpp',
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/studies', glob('studies/*.yaml')),
        ('share/' + package_name + '/views', glob('views/*')),
    ],
    # mcap writes sim_node's recordings; mcap-ros2-support decodes them in panhard-replay;
    # numba compiles the nonlinear model's integrator (model.kind nonlinear).
    install_requires=['setuptools', 'numpy', 'scipy', 'pyyaml', 'matplotlib', 'mcap',
                      'mcap-ros2-support', 'numba'],
    extras_require={
        'ros': ros_wheels,
        # panhard-study: Dask distributed for the cases, pyarrow for the Parquet table; pandas
        # for its tables and for Run.to_pandas().
        'study': ['dask[distributed]', 'pyarrow', 'pandas'],
        'test': [
            'pytest',
            # make check runs on both cores.
            'pytest-xdist',
            'flake8',
            'pydocstyle',
            'flake8-blind-except',
            'flake8-builtins',
            'flake8-class-newline',
            'flake8-comprehensions',
            'flake8-deprecated',
            'flake8-docstrings',
            'flake8-import-order',
            'flake8-quotes',
            'ros-ament-flake8',
            'ros-ament-pep257',
            'colcon-common-extensions',
            'hypothesis',
            'rosbags',
            # The URDF parser of ROS (urdf_parser_py), to read the robot model independently.
            'urdfdom-py',
        ],
    },
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='panhard_ros developers',
    maintainer_email='panhard-ros@example.com',
    description='Real-time roll-plane dynamics of a Panhard-rod beam-axle vehicle for ROS 2.',
    license='Apache-2.0',
    cmdclass={'install': InstallPreparing, 'develop': DevelopPreparing},
    entry_points={
        'console_scripts': [
            'sim_node = panhard_ros.ros.sim_node:main',
            'excitation_node = panhard_ros.ros.excitation_node:main',
            'reproduce = panhard_ros.cli.reproduce:main',
            'panhard-reproduce = panhard_ros.cli.reproduce:main',
            'replay = panhard_ros.cli.replay:main',
            'panhard-replay = panhard_ros.cli.replay:main',
            'panhard-demo = panhard_ros.cli.demo:main',
            'study = panhard_ros.cli.study:main',
            'panhard-study = panhard_ros.cli.study:main',
            'panhard-closed-loop = panhard_ros.cli.closed_loop:main',
            'controller_node = panhard_ros.ros.controller_node:main',
            'prepare = panhard_ros.cli.prepare:main',
            'panhard-prepare = panhard_ros.cli.prepare:main',
        ],
    },
)
