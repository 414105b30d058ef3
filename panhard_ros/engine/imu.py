"""
A strapdown IMU on the sprung mass: what its accelerometers and gyroscopes read.

The sensor's axes are the sprung mass's body axes (the `sprung_mass` frame: x forward, y left,
z up when the body is level), and it sits at a mounting point given in those axes from the
sprung cg. The accelerometers read specific force: the mounting point's inertial acceleration
less gravity, so a level vehicle at rest reads +g on z (REP 145). The model's inertial
accelerations include the vehicle's own lateral acceleration (the cornering a_y), so a steady
turn is felt as a real IMU feels it. The roll-plane model has no forward speed, yaw or pitch:
the gyroscopes read the roll rate about x and nothing about y or z.

Optional errors, as a simulator's IMU usually has them (Gazebo's): white noise of a standard
deviation per sample (a datasheet's noise density N gives N sqrt(rate) per sample) and a
turn-on bias per axis, drawn once. Both come from `imu.seed`: the n-th sample's noise is a
function of the seed and n alone, so the same run gives the same readings, whatever the host.
"""

from typing import NamedTuple

import numpy as np

from .clocked import whole_steps
from ..physics.parameters import checked_values, ParameterError
from ..physics.parameters import ParameterSpec as P

IMU_PARAMETERS = (
    P('imu.rate_hz', 100.0,
      'rate of the simulated IMU on `imu` (0: off); its period must be a whole number of '
      'integration steps', 'Hz', 0.0, 10000.0, read_only=True),
    P('imu.frame_id', 'imu_link', "the IMU's frame, fixed to the sprung mass at the mounting "
      'point (robot_description has it)', read_only=True),
    P('imu.mount_x_m', 0.0, 'mounting point ahead of the sprung cg, body axes (no effect in the '
      'roll plane)', 'm', -20.0, 20.0, read_only=True),
    P('imu.mount_y_m', 0.0, 'mounting point left of the sprung cg, body axes', 'm', -20.0, 20.0,
      read_only=True),
    P('imu.mount_z_m', 0.0, 'mounting point above the sprung cg, body axes', 'm', -20.0, 20.0,
      read_only=True),
    P('imu.accelerometer_noise_m_per_s2', 0.0,
      'standard deviation of the white noise on each accelerometer sample, each axis', 'm/s^2',
      0.0, 100.0, read_only=True),
    P('imu.gyroscope_noise_rad_per_s', 0.0,
      'standard deviation of the white noise on each gyroscope sample, each axis', 'rad/s',
      0.0, 10.0, read_only=True),
    P('imu.accelerometer_bias_m_per_s2', 0.0,
      "standard deviation of each accelerometer axis's turn-on bias (drawn once)", 'm/s^2',
      0.0, 100.0, read_only=True),
    P('imu.gyroscope_bias_rad_per_s', 0.0,
      "standard deviation of each gyroscope axis's turn-on bias (drawn once)", 'rad/s',
      0.0, 10.0, read_only=True),
    P('imu.seed', 0, 'seed of the noise and the biases', low=0, high=2 ** 31 - 1,
      read_only=True),
)
_SPECS = {spec.name: spec for spec in IMU_PARAMETERS}

# The outputs a reading is made of (physics.roll_plane's names), in the order `reading` takes them.
SPRUNG_KINEMATICS = ('sprung_roll_rad', 'sprung_vroll_rate_rad_per_s', 'sprung_ay_m_per_s2',
                     'sprung_az_m_per_s2', 'sprung_aroll_rad_per_s2')
NOISE_BLOCK = 1024   # samples drawn per generator: the n-th sample's noise depends on seed and n


class ImuSettings(NamedTuple):
    """The IMU's parameters (IMU_PARAMETERS without the `imu.` prefix)."""

    rate_hz: float
    frame_id: str
    mount_x_m: float
    mount_y_m: float
    mount_z_m: float
    accelerometer_noise_m_per_s2: float
    gyroscope_noise_rad_per_s: float
    accelerometer_bias_m_per_s2: float
    gyroscope_bias_rad_per_s: float
    seed: int

    @classmethod
    def from_parameters(cls, values) -> 'ImuSettings':
        """Take the settings from node parameters (name -> value), defaults where absent; check."""
        return cls(**checked_values(IMU_PARAMETERS, values))

    @property
    def mount_m(self) -> np.ndarray:
        """Return the mounting point from the sprung cg in body axes, m."""
        return np.array([self.mount_x_m, self.mount_y_m, self.mount_z_m])

    def period_steps(self, step_s: float) -> int:
        """
        Return the IMU's period in integration steps (0: off).

        ParameterError naming imu.rate_hz unless the period is a whole number of steps.
        """
        if self.rate_hz == 0.0:
            return 0
        whole = whole_steps(1.0 / self.rate_hz, step_s)
        if not whole:
            raise ParameterError(
                f'imu.rate_hz = {self.rate_hz:g}: its period must be a whole number of '
                f'integration.step_s = {step_s:g} s steps (e.g. {1.0 / step_s:g} Hz, '
                f'{0.5 / step_s:g} Hz, {0.1 / step_s:g} Hz)')
        return whole

    def covariances(self):
        """Return the diagonal variances of (angular rate, specific force): noise and bias."""
        return (self.gyroscope_noise_rad_per_s ** 2 + self.gyroscope_bias_rad_per_s ** 2,
                self.accelerometer_noise_m_per_s2 ** 2 + self.accelerometer_bias_m_per_s2 ** 2)


def strapdown_reading(kinematics, mount_m, gravity_m_per_s2):
    """
    Return (angular rate, specific force) in body axes of an IMU at `mount_m` on the sprung mass.

    `kinematics` are SPRUNG_KINEMATICS: the roll, its rate and acceleration, and the cg's
    inertial acceleration in road axes (y, z). The point's acceleration is the cg's plus
    alpha x r + omega x (omega x r), with omega and alpha along x and r the lever in road axes;
    the specific force is that less gravity, turned into body axes.
    """
    roll, rate, ay, az, aroll = kinematics
    c, s = np.cos(roll), np.sin(roll)
    ry = c * mount_m[1] - s * mount_m[2]
    rz = s * mount_m[1] + c * mount_m[2]
    fy = ay - aroll * rz - rate * rate * ry
    fz = az + aroll * ry - rate * rate * rz + gravity_m_per_s2
    zero = np.zeros_like(roll)
    angular_rate = np.array([rate, zero, zero])
    specific_force = np.array([zero, c * fy + s * fz, -s * fy + c * fz])
    return angular_rate, specific_force


# A full vehicle's (physics.full_vehicle's names), in the order `body_reading` takes them, and
# the input it also reads: the vehicle's longitudinal acceleration (the body has no x motion).
BODY_KINEMATICS = ('sprung_roll_rad', 'sprung_pitch_rad', 'sprung_vroll_rate_rad_per_s',
                   'sprung_vpitch_rate_rad_per_s', 'sprung_ay_m_per_s2', 'sprung_az_m_per_s2',
                   'sprung_aroll_rad_per_s2', 'sprung_apitch_rad_per_s2')
LONGITUDINAL_INPUT = 'longitudinal_acceleration_m_per_s2'


def body_reading(kinematics, longitudinal_m_per_s2, mount_m, gravity_m_per_s2):
    """
    Return (angular rate, specific force) in body axes of an IMU on a body in roll and pitch.

    `kinematics` are BODY_KINEMATICS (the roll phi, the pitch theta, their rates and
    accelerations, the cg's inertial y and z accelerations), `longitudinal_m_per_s2` the cg's
    x acceleration. The body's attitude is R = Ry(theta) Rx(phi) (no yaw; + pitch is nose down,
    REP 103), so that its rates are (phi', theta' cos phi, -theta' sin phi) in body axes; the
    point's acceleration is the cg's plus alpha x r + omega x (omega x r) in road axes, and the
    specific force that less gravity, turned into body axes. With no pitch (nor its rates) and
    no longitudinal acceleration it is `strapdown_reading`'s, which it then returns.
    """
    roll, pitch, roll_rate, pitch_rate, ay, az, aroll, apitch = kinematics
    if not (np.any(pitch) or np.any(pitch_rate) or np.any(apitch)
            or np.any(longitudinal_m_per_s2)):
        return strapdown_reading((roll, roll_rate, ay, az, aroll), mount_m, gravity_m_per_s2)
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    mx, my, mz = (float(v) for v in mount_m)
    zero = 0.0 * roll
    # R = Ry(pitch) Rx(roll), body to road axes (its columns are the body's axes), element by
    # element: scalars (the node's samples) and arrays (a run's) alike, without small-array
    # numpy calls. r = R m is the lever in road axes.
    r00, r01, r02 = cp, sp * sr, sp * cr
    r10, r11, r12 = zero, cr, -sr
    r20, r21, r22 = -sp, cp * sr, cp * cr
    rx = r00 * mx + r01 * my + r02 * mz
    ry = r10 * mx + r11 * my + r12 * mz
    rz = r20 * mx + r21 * my + r22 * mz
    wx, wy, wz = roll_rate * cp, pitch_rate, -roll_rate * sp
    bx, by, bz = (aroll * cp - roll_rate * pitch_rate * sp, apitch,
                  -aroll * sp - roll_rate * pitch_rate * cp)
    # alpha x r, omega x r and omega x (omega x r).
    cx, cy, cz = by * rz - bz * ry, bz * rx - bx * rz, bx * ry - by * rx
    vx, vy, vz = wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx
    dx, dy, dz = wy * vz - wz * vy, wz * vx - wx * vz, wx * vy - wy * vx
    ax = longitudinal_m_per_s2 + zero + cx + dx
    ay = ay + zero + cy + dy
    az = az + zero + cz + dz + gravity_m_per_s2
    specific_force = np.array([r00 * ax + r10 * ay + r20 * az, r01 * ax + r11 * ay + r21 * az,
                               r02 * ax + r12 * ay + r22 * az])
    angular_rate = np.array([roll_rate + zero, pitch_rate * cr, -pitch_rate * sr])
    return angular_rate, specific_force


def roll_plane_reading(angular_rate, specific_force) -> tuple:
    """
    Return what a reading says of the roll plane: (roll rate, specific force y, z), body axes.

    The other axes carry nothing in a roll-plane model (no yaw or pitch, no longitudinal
    motion).
    """
    return angular_rate[0], specific_force[1], specific_force[2]


def compared_reading(angular_rate, specific_force, full_vehicle=False) -> tuple:
    """
    Return what the replay compares of a reading: the roll plane's three, a full vehicle's six.

    One reading's axes, or rows of several readings' (arrays of 3 rows) alike.

    The roll plane's `roll_plane_reading`; a full vehicle's rates and specific force on all
    three axes (it pitches, and its braking reads on x).
    """
    if full_vehicle:
        return (*angular_rate, *specific_force)
    return roll_plane_reading(angular_rate, specific_force)


class StrapdownImu:
    """The IMU of `settings`: its biases, and readings with their errors, sample by sample."""

    def __init__(self, settings: ImuSettings):
        self.settings = settings
        bias = np.random.default_rng(np.random.SeedSequence(settings.seed, spawn_key=(0,)))
        draws = bias.standard_normal(6)
        self.gyroscope_bias_rad_per_s = draws[:3] * settings.gyroscope_bias_rad_per_s
        self.accelerometer_bias_m_per_s2 = draws[3:] * settings.accelerometer_bias_m_per_s2
        self._noisy = (settings.gyroscope_noise_rad_per_s > 0.0
                       or settings.accelerometer_noise_m_per_s2 > 0.0)
        self._block = (-1, None)
        self.samples = 0   # readings taken: the next one's index

    def noise(self, index: int) -> np.ndarray:
        """Return the unit normal draws (6) of sample `index`: a function of the seed and index."""
        block, rows = self._block
        if block != index // NOISE_BLOCK:
            block = index // NOISE_BLOCK
            rng = np.random.default_rng(np.random.SeedSequence(self.settings.seed,
                                                               spawn_key=(1, block)))
            rows = rng.standard_normal((NOISE_BLOCK, 6))
            self._block = (block, rows)
        return rows[index % NOISE_BLOCK]

    def read(self, kinematics, gravity_m_per_s2: float, longitudinal_m_per_s2=None):
        """
        Return the next sample's (angular rate, specific force), body axes, errors included.

        `kinematics` are SPRUNG_KINEMATICS now (a roll plane), or BODY_KINEMATICS with the
        longitudinal acceleration (a full vehicle); the sample index advances by one.
        """
        if longitudinal_m_per_s2 is None:
            rate, force = strapdown_reading(kinematics, self.settings.mount_m, gravity_m_per_s2)
        else:
            rate, force = body_reading(kinematics, longitudinal_m_per_s2, self.settings.mount_m,
                                       gravity_m_per_s2)
        return self._with_errors(rate, force)

    def read_rows(self, kinematics, gravity_m_per_s2: float):
        """
        Return the next samples' angular rates and specific forces, rows of 3, as `read` does.

        `kinematics` are rows of SPRUNG_KINEMATICS (a roll plane: its reading is element by
        element, the same bits for a row or many); the sample index advances by their count.
        """
        kinematics = np.asarray(kinematics, dtype=float)
        rate, force = strapdown_reading(kinematics.T, self.settings.mount_m, gravity_m_per_s2)
        return self._with_errors(rate.T, force.T)

    def _with_errors(self, rate, force):
        """Add the biases and the noise of the next samples (rows, or one sample's 3)."""
        rate = rate + self.gyroscope_bias_rad_per_s
        force = force + self.accelerometer_bias_m_per_s2
        count = len(rate) if rate.ndim == 2 else 1
        if self._noisy:
            indices = range(self.samples, self.samples + count)
            draws = np.array([self.noise(i) for i in indices]).reshape(rate.shape[:-1] + (6,))
            rate = rate + draws[..., :3] * self.settings.gyroscope_noise_rad_per_s
            force = force + draws[..., 3:] * self.settings.accelerometer_noise_m_per_s2
        self.samples += count
        return rate, force
