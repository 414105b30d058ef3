"""
A full vehicle's outputs as ROS messages: what sim_node publishes for a `vehicle.axles` file.

The body: `sprung/odometry` (pose in the road frame with its roll and pitch, twist in body axes)
and `sprung/acceleration`; each axle `<axle>/odometry`, `<axle>/acceleration` and
`<axle>/roll_centre`; `forces` (every axle's spring, damper, tyre and lateral link forces,
named `<axle>_spring_left` ...), `load_transfer` (the roll plane's four values for the whole
vehicle, then each axle's LTR), `tyre_contact` (per wheel), `joint_states` (the robot model's,
`ros.robot_model.full_vehicle_urdf`) and `imu`. Each topic is a prototype and the values of its
varying fields, as `ros.messages` has them for the roll plane (packed by `ros.packed`).
"""

import math

from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState

from . import messages
from .robot_model import full_vehicle_joint_names, full_vehicle_joint_positions, SPRUNG_LINK

# An axle's force outputs (physics.full_vehicle), named `<axle>_<force>`, in the model's order.
AXLE_FORCES = ('spring_left', 'damper_left', 'tyre_left', 'spring_right', 'damper_right',
               'tyre_right', 'tyre_lateral', 'panhard_rod', 'lateral_link')
# A wheel's entries in `tyre_contact`, named `<wheel>_<entry>`, then `rolled_over`.
CONTACT_ENTRIES = ('in_contact', 'lift_offs', 'landings', 'airborne_s')


def quaternion_of_attitude(roll_rad: float, pitch_rad: float):
    """Return (x, y, z, w) of the attitude Ry(pitch) Rx(roll) (engine.imu.body_reading's)."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    return cp * sr, sp * cr, -sp * sr, cp * cr


def force_names(model) -> tuple:
    """Return `forces`' names: each axle's AXLE_FORCES outputs, axle by axle."""
    names = set(model.system.output_names)
    return tuple(f'{axle}_{force}' for axle in model.vehicle.axle_names for force in AXLE_FORCES
                 if f'{axle}_{force}' in names)


def load_transfer_names(vehicle) -> tuple:
    """
    Return `load_transfer`'s names: the roll plane's four, then `<axle>_load_transfer_ratio`.

    Then the look-ahead's: `<axle>_predicted_load_transfer_ratio`, and `time_to_lift_s`.
    """
    axles = vehicle.axle_names
    return (messages.LOAD_TRANSFER_NAMES + tuple(f'{a}_load_transfer_ratio' for a in axles)
            + tuple(f'{a}_{messages.PREVIEW_NAMES[0]}' for a in axles)
            + messages.PREVIEW_NAMES[1:])


def tyre_contact_names(vehicle) -> tuple:
    """Return `tyre_contact`'s names: CONTACT_ENTRIES per wheel, then `rolled_over`."""
    return tuple(f'{w}_{entry}' for entry in CONTACT_ENTRIES
                 for w in vehicle.wheel_names) + ('rolled_over',)


class FullVehicleOutputs:
    """
    The topics of one full vehicle: `topics` (key -> (type, name)), `prototypes`, `values`.

    The keys are the recording's and the publishers' (`sprung_odom`, `front_odom`, ...).
    """

    def __init__(self, model, frame_id: str, imu_prototype):
        self.model = model
        vehicle = self.vehicle = model.vehicle
        self.body_x_m = float(model.body.cg_m[0])
        self.forces = force_names(model)
        joints = full_vehicle_joint_names(vehicle)
        self.topics = {'sprung_odom': (Odometry, 'sprung/odometry'),
                       'sprung_accel': (AccelStamped, 'sprung/acceleration')}
        self.prototypes = {
            'sprung_odom': (messages.odometry_prototype(frame_id, SPRUNG_LINK),
                            messages.ODOMETRY_FIELDS),
            'sprung_accel': (messages.acceleration_prototype(frame_id),
                             messages.ACCELERATION_FIELDS),
        }
        for axle in vehicle.axle_names:
            self.topics.update({f'{axle}_odom': (Odometry, f'{axle}/odometry'),
                                f'{axle}_accel': (AccelStamped, f'{axle}/acceleration'),
                                f'{axle}_roll_centre': (PointStamped, f'{axle}/roll_centre')})
            self.prototypes.update({
                f'{axle}_odom': (messages.odometry_prototype(frame_id, f'{axle}_axle'),
                                 messages.ODOMETRY_FIELDS),
                f'{axle}_accel': (messages.acceleration_prototype(frame_id),
                                  messages.ACCELERATION_FIELDS),
                f'{axle}_roll_centre': (messages.point_prototype(frame_id),
                                        messages.POINT_FIELDS),
            })
        for key, names in (('forces', self.forces),
                           ('load_transfer', load_transfer_names(vehicle)),
                           ('tyre_contact', tyre_contact_names(vehicle)),
                           ('joint_states', joints)):
            msg = JointState()
            msg.name = list(names)
            field = 'effort' if key == 'forces' else 'position'
            self.topics[key] = (JointState, key)
            self.prototypes[key] = (msg, ((field, len(names)),))
        self.topics['imu'] = (Imu, 'imu')
        self.prototypes['imu'] = (imu_prototype, messages.IMU_FIELDS)

    def values(self, y, threshold: float, counts, preview=None):
        """
        Return (first, then): the ticks' (key, value function, arguments) in publishing order.

        `y` are the session's outputs, `threshold` the LTR warning threshold, `counts` the
        session's `contact_counts`, `preview` the look-ahead's (None: none). First what a
        rollover warning acts on (the forces, the load transfer, the body's odometry), then the
        rest; the IMU goes out between them.
        """
        first = [('forces', _forces_values, (self.forces, y)),
                 ('load_transfer', _load_transfer_values, (self.vehicle, y, threshold, preview)),
                 ('sprung_odom', body_odometry_values, (y, self.body_x_m))]
        then = [('sprung_accel', body_acceleration_values, (y,))]
        for axle, parameters in zip(self.vehicle.axle_names, self.vehicle.axles):
            then += [(f'{axle}_odom', messages.odometry_values, (y, axle, parameters.x_m)),
                     (f'{axle}_accel', messages.acceleration_values, (y, axle)),
                     (f'{axle}_roll_centre', messages.point_values,
                      (y[f'{axle}_roll_centre_y_m'], y[f'{axle}_roll_centre_z_m'],
                       parameters.x_m))]
        then += [('joint_states', full_vehicle_joint_positions, (self.vehicle, y)),
                 ('tyre_contact', _tyre_contact_values, (self.vehicle, y, counts))]
        return first, then


def body_odometry_values(y, x_m: float):
    """ODOMETRY_FIELDS of the body: pose (its cg at `x_m`, roll and pitch), twist in body axes."""
    roll, pitch = y['sprung_roll_rad'], y['sprung_pitch_rad']
    vy, vz = y['sprung_vy_m_per_s'], y['sprung_vz_m_per_s']
    roll_rate, pitch_rate = y['sprung_vroll_rate_rad_per_s'], y['sprung_vpitch_rate_rad_per_s']
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    # R^T v and the body rates of R = Ry(pitch) Rx(roll) (engine.imu.body_reading's).
    return (x_m, y['sprung_y_m'], y['sprung_z_m'], *quaternion_of_attitude(roll, pitch),
            -sp * vz, cr * vy + cp * sr * vz, -sr * vy + cp * cr * vz,
            roll_rate, pitch_rate * cr, -pitch_rate * sr)


def body_acceleration_values(y):
    """ACCELERATION_FIELDS of the body's cg: linear and angular accelerations, road axes."""
    pitch = y['sprung_pitch_rad']
    roll_rate, pitch_rate = y['sprung_vroll_rate_rad_per_s'], y['sprung_vpitch_rate_rad_per_s']
    aroll, apitch = y['sprung_aroll_rad_per_s2'], y['sprung_apitch_rad_per_s2']
    cp, sp = math.cos(pitch), math.sin(pitch)
    # d/dt of the rate (roll_rate Ry(pitch) e_x + pitch_rate e_y) of Ry(pitch) Rx(roll).
    return (0.0, y['sprung_ay_m_per_s2'], y['sprung_az_m_per_s2'],
            aroll * cp - roll_rate * pitch_rate * sp, apitch,
            -aroll * sp - roll_rate * pitch_rate * cp)


def _forces_values(names, y):
    return [float(y[name]) for name in names]


def _load_transfer_values(vehicle, y, threshold, preview):
    return (*messages.warning_values(y['load_transfer_ratio'], threshold, y['tyre_lift_off']),
            *(float(y[f'{a}_load_transfer_ratio']) for a in vehicle.axle_names),
            *messages.preview_values(preview, len(vehicle.axle_names)))


def _tyre_contact_values(vehicle, y, counts):
    wheels = vehicle.wheel_names
    return (*(float(y[f'{w}_in_contact']) for w in wheels),
            *(float(counts[f'lift_offs_{w}']) for w in wheels),
            *(float(counts[f'landings_{w}']) for w in wheels),
            *(float(counts[f'airborne_{w}_s']) for w in wheels),
            1.0 if y['rolled_over'] else 0.0)
