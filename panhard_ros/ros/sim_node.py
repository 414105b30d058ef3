"""
sim_node: a vehicle's model integrated in real time (or on /clock) from subscribed inputs.

A roll-plane vehicle by default (the thesis's); a full vehicle (several axles, pitch) with a
params file that lists `vehicle.axles`: its topics are `ros.full_vehicle_messages`'.

Inputs (sensor-data QoS): `road_profile` (sensor_msgs/JointState, names left/right, position m,
velocity m/s or empty) and `lateral_acceleration` (geometry_msgs/AccelStamped, or sensor_msgs/Imu
by parameter); with actuators on (engine.actuators), `panhard_rod_command` and `anti_roll_command`
(sensor_msgs/JointState, reliable). Outputs (reliable, depth 10), stamped with the simulation
time on the node clock:
`sprung/odometry`, `unsprung/odometry`, `sprung/acceleration`, `unsprung/acceleration`,
`roll_centre`, `forces`, `load_transfer`, `markers`, `joint_states`, `imu` (sensor_msgs/Imu: a
strapdown IMU on the sprung mass, engine.imu), `actuators` (the applied values) and
`/diagnostics`;
`robot_description` (std_msgs/String, transient local: the URDF of ros.robot_model, again on
every rebuild). Services `~/reset` and `~/pause`. The README documents every topic, frame, unit,
sign and parameter.
"""

import ctypes
import importlib.util
import math
import sys
import threading
import time
import traceback

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, PointStamped, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy._rclpy_pybind11 import RCLError
from rclpy.clock import JumpThreshold
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger
from visualization_msgs.msg import MarkerArray

from . import messages
from .diagnostics import SimulationDiagnostics
from .direct_inputs import DirectInputs
from .full_vehicle_messages import FullVehicleOutputs
from .message_batches import session_batch, stamp_to_s
from .node_main import run_node, vehicle_source
from .packed import PackedMessage, serialize
from .parameter_descriptors import declare, help_lines, refuse_undeclared
from .robot_model import full_vehicle_urdf, joint_positions, urdf
from .session_recorder import SessionRecorder
from .starting import StartingUp
from ..engine.acceptance import INPUT_PARAMETERS, InputLimits
from ..engine.actuators import ACTUATOR_PARAMETERS, ActuatorSettings, COMMAND_TOPICS
from ..engine.clocked import ns_to_s, s_to_ns
from ..engine.imu import IMU_PARAMETERS, ImuSettings
from ..engine.lockstep import LOCKSTEP_PARAMETERS, LockstepGate, period_steps
from ..engine.session import FULL_VEHICLE_SESSION_PARAMETERS, model_from_parameters
from ..engine.session import INTEGRATION_PARAMETERS, LTR_WARNING_PARAMETER
from ..engine.session import session_from_parameters
from ..physics.drawing import roll_plane_drawing, spring_compressions
from ..physics.full_vehicle_parameters import flat_specs, vehicle_from_flat
from ..physics.kernels import kernel_for
from ..physics.kinetostatics import ConvergenceError
from ..physics.parameters import (
    ModelOptions,
    ParameterError,
    schema_specs,
    TablePairIncomplete,
    VehicleParameters,
)
from ..physics.parameters import ParameterSpec as P
from ..recording.writer import qos_yaml

PR_SET_TIMERSLACK = 29   # linux/prctl.h

# The node's own settings, beside the vehicle and model parameters (PARAMETERS has all three).
NODE_PARAMETERS = (
    P('frame_id', 'road', 'frame of poses, accelerations, the roll centre and markers',
      read_only=True),
    *INTEGRATION_PARAMETERS,
    P('publish_rate_hz', 100.0, 'rate of the state outputs', 'Hz', 1.0, 1000.0, read_only=True),
    P('markers_rate_hz', 10.0, 'rate of the MarkerArray (0: off)', 'Hz', 0.0, 100.0,
      read_only=True),
    P('diagnostics_period_s', 1.0, 'period of /diagnostics', 's', 0.1, 60.0, read_only=True),
    P('input.lateral_acceleration_type', 'accel_stamped',
      "message type on lateral_acceleration (and a full vehicle's longitudinal_acceleration): "
      'accel_stamped (geometry_msgs/AccelStamped) or imu (sensor_msgs/Imu)',
      choices=('accel_stamped', 'imu'), read_only=True),
    P('input.queue_depth', 1000,
      'messages each input subscription holds until the node takes them (sensor-data QoS, best '
      'effort); beyond it the oldest are dropped: 1000 holds input.max_age_s at 2 kHz',
      low=1, high=10000, read_only=True),
    *INPUT_PARAMETERS,
    P('recording.path', '',
      'MCAP file (*.mcap) or folder to record inputs, outputs and parameters to; empty: off',
      read_only=True),
    P('recording.split_size_mb', 0.0,
      'start a new file when the current one reaches this size (0: never)', 'MB', 0.0, 1e6,
      read_only=True),
    P('recording.split_duration_s', 0.0, 'start a new file after this much recorded time '
      '(0: never)', 's', 0.0, 1e7, read_only=True),
    P('recording.flush_period_s', 0.5,
      'close the open chunk this often: at most this much is lost if the process is killed',
      's', 0.05, 10.0, read_only=True),
    P('recording.compression', 'zstd', 'chunk compression', choices=('zstd', 'lz4', 'none'),
      read_only=True),
    LTR_WARNING_PARAMETER,
    P('rollover.preview_horizon_s', 2.0,
      'how far ahead the look-ahead runs the model from a published tick to predict the LTR '
      'and the time to wheel lift (0: off)', 's', 0.0, 10.0),
    P('rollover.preview_points', 40,
      "points over the look-ahead's horizon (the time to lift is interpolated between them)",
      low=1, high=1000),
    P('rollover.preview_inputs', 'extrapolated',
      "the look-ahead's inputs: held, or extrapolated (the lateral acceleration at the slope of "
      'its last two samples; the road held)', choices=('held', 'extrapolated')),
    P('rollover.nonlinear_preview_period_s', 0.1,
      "how often a nonlinear model's look-ahead runs the model ahead (it costs a run over the "
      'horizon); between, the last one is published with its time to lift counted down. A '
      "linear model's runs at every published tick; either, while nothing takes load_transfer "
      '(no subscriber, no recording), once a diagnostics period', 's', 0.0, 10.0),
    P('rollover.time_to_lift_warning_s', 1.0,
      'WARN on /diagnostics while the look-ahead predicts a wheel lift sooner than this',
      's', 0.0, 60.0),
    *IMU_PARAMETERS,
    *ACTUATOR_PARAMETERS,
    *LOCKSTEP_PARAMETERS,
)
PARAMETERS = (*schema_specs(VehicleParameters, 'vehicle'), *schema_specs(ModelOptions, 'model'),
              *NODE_PARAMETERS)
# A full vehicle's node settings: the roll plane's and where its road comes from.
FULL_VEHICLE_NODE_PARAMETERS = (*NODE_PARAMETERS, *FULL_VEHICLE_SESSION_PARAMETERS)
# The force tables' lists (pairs of double arrays).
_TABLE_PARAMETERS = frozenset(spec.name for spec in PARAMETERS if spec.kind is tuple)

_REBUILD_PREFIXES = ('vehicle.', 'model.', 'axle.', 'bogie.', 'payload.')


def full_vehicle_parameters(overrides) -> tuple:
    """
    Return the specs sim_node declares for a full vehicle, from its overrides (name -> value).

    The vehicle's (`physics.full_vehicle_parameters.flat_specs`: `vehicle.axles` and the other
    lists name the sections there are), then FULL_VEHICLE_NODE_PARAMETERS.
    """
    return (*flat_specs(overrides), *FULL_VEHICLE_NODE_PARAMETERS)


def tighten_timer_slack(slack_ns: int = 1000) -> bool:
    """
    Have Linux wake the calling thread within `slack_ns` of its timeouts; False where it cannot.

    The default slack of 50 us adds to the lateness of every tick, and so to the latency of every
    output; the thread sleeps about 100 times a second, so a tighter slack costs no CPU.
    """
    if not sys.platform.startswith('linux'):
        return False
    try:
        return ctypes.CDLL(None, use_errno=True).prctl(PR_SET_TIMERSLACK, slack_ns, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


class SimNode(Node):
    """The simulation node (see the module docstring and the README for the interface)."""

    def __init__(self, vehicle_source=None, prepare_in_background=False, **kwargs):
        """
        Start the node; `vehicle_source` names where its parameters came from (a file).

        A nonlinear model's kernel that numba has not cached yet is compiled first (tens of
        seconds, `physics.kernels`): with `prepare_in_background` (the executable's) on another
        thread while the node's parameter services answer and /diagnostics says "starting",
        the simulation started when it is done; otherwise here.
        """
        super().__init__('sim_node', **kwargs)
        self.failure = None   # the stepping thread's unexpected error, if it stopped on one
        self.finished = False   # lockstep: lockstep.end_time_s reached
        self.starting = None   # a kernel being compiled before the simulation starts
        overrides = {name: p.value for name, p in self._parameter_overrides.items()}
        full_vehicle = 'vehicle.axles' in overrides
        if full_vehicle:
            specs, node_specs = full_vehicle_parameters(overrides), FULL_VEHICLE_NODE_PARAMETERS
        else:
            specs, node_specs = PARAMETERS, NODE_PARAMETERS
        self._node_specs = {spec.name: spec for spec in node_specs}
        declare(self, specs)
        refuse_undeclared(self)
        self._load_settings()
        self._lockstep_ns = None   # lockstep: the simulation time, the node's clock
        if self._settings['lockstep.enabled']:
            if self.get_parameter('use_sim_time').value:
                raise ParameterError('lockstep.enabled = True drives /clock itself: '
                                     'use_sim_time must be false')
            period_steps(self._settings['lockstep.period_s'],
                         self._settings['integration.step_s'],
                         self._settings['integration.max_substeps_per_tick'])
            self._lockstep_ns = s_to_ns(self._settings['lockstep.start_time_s'])
        self._actuators = ActuatorSettings.from_parameters(self._settings)
        vehicle, options = self._vehicle_from_parameters()
        # /diagnostics from the start: it says "starting" while a kernel compiles.
        self._diagnostics_pub = self.create_publisher(
            DiagnosticArray, '/diagnostics', QoSProfile(depth=10,
                                                        reliability=ReliabilityPolicy.RELIABLE),
            event_callbacks=PublisherEventCallbacks(use_default_callbacks=False))
        self.add_on_set_parameters_callback(self._refuse_while_starting)
        kernel = kernel_for(options.kind, full_vehicle)
        if prepare_in_background and kernel is not None and not kernel.is_cached():
            self.starting = StartingUp(self, kernel,
                                       lambda: self._start(vehicle, options, vehicle_source),
                                       self._diagnostics_pub,
                                       self._settings['diagnostics_period_s'])
        else:
            self._start(vehicle, options, vehicle_source)

    def _start(self, vehicle, options, vehicle_source):
        """Build the session, the publishers, subscriptions and services; start stepping."""
        self.starting = None
        self._warned = {}
        self._lock = threading.RLock()
        self._lift_offs = 0
        self._pending = None   # a rebuild validated and built, waiting to be installed
        self._awaiting = None   # lockstep: (topics without a publisher, since) before it starts
        self.held_tables = ''   # a table pair set one list at a time: why it is not yet applied
        self.session = session_from_parameters(self._settings, vehicle, options,
                                               time_s=self._now_s())
        self._imu = ImuSettings.from_parameters(self._settings)
        self._outputs = self.session.outputs()
        self._preview = None   # the look-ahead at the last published tick
        frame = self._settings['frame_id']
        imu_prototype = messages.imu_prototype(self._imu.frame_id, *self._imu.covariances())
        # A full vehicle's topics (None: the roll plane's, below).
        self._full_vehicle = (FullVehicleOutputs(self.session.model, frame, imu_prototype)
                              if self.session.built.full_vehicle else None)

        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        # Outputs without rclpy's default QoS-event handlers: each handler joins every executor
        # wait, and its DDS status condition wakes the executor on writes.
        outputs = {
            'sprung_odom': (Odometry, 'sprung/odometry'),
            'unsprung_odom': (Odometry, 'unsprung/odometry'),
            'sprung_accel': (AccelStamped, 'sprung/acceleration'),
            'unsprung_accel': (AccelStamped, 'unsprung/acceleration'),
            'roll_centre': (PointStamped, 'roll_centre'),
            'forces': (JointState, 'forces'),
            'load_transfer': (JointState, 'load_transfer'),
            'tyre_contact': (JointState, 'tyre_contact'),
            'markers': (MarkerArray, 'markers'),
            'joint_states': (JointState, 'joint_states'),
            'imu': (Imu, 'imu'),
            'suspension': (JointState, 'suspension'),
        }
        if self._actuators.enabled:
            outputs['actuators'] = (JointState, 'actuators')
        if self._full_vehicle is not None:
            outputs = self._full_vehicle.topics
        # The IMU's samples of a tick go out together: its queue holds two ticks' worth.
        per_tick = math.ceil(self._imu.rate_hz / self._settings['publish_rate_hz'])
        qos = {'imu': QoSProfile(depth=max(10, 2 * per_tick),
                                 reliability=ReliabilityPolicy.RELIABLE)}
        self._pub = {
            key: self.create_publisher(
                kind, topic, qos.get(key, reliable),
                event_callbacks=PublisherEventCallbacks(use_default_callbacks=False))
            for key, (kind, topic) in outputs.items()
        }
        self._pub['diagnostics'] = self._diagnostics_pub
        # The per-tick outputs are packed into serialised templates (see ros.packed).
        self._packed = {
            'sprung_odom': PackedMessage(messages.odometry_prototype(frame, 'sprung_mass'),
                                         messages.ODOMETRY_FIELDS),
            'unsprung_odom': PackedMessage(messages.odometry_prototype(frame, 'unsprung_mass'),
                                           messages.ODOMETRY_FIELDS),
            'sprung_accel': PackedMessage(messages.acceleration_prototype(frame),
                                          messages.ACCELERATION_FIELDS),
            'unsprung_accel': PackedMessage(messages.acceleration_prototype(frame),
                                            messages.ACCELERATION_FIELDS),
            'roll_centre': PackedMessage(messages.point_prototype(frame), messages.POINT_FIELDS),
            'forces': PackedMessage(messages.forces_prototype(), messages.FORCES_FIELDS),
            'load_transfer': PackedMessage(messages.load_transfer_prototype(),
                                           messages.LOAD_TRANSFER_FIELDS),
            'tyre_contact': PackedMessage(messages.tyre_contact_prototype(),
                                          messages.TYRE_CONTACT_FIELDS),
            'joint_states': PackedMessage(messages.joint_states_prototype(),
                                          messages.JOINT_STATE_FIELDS),
            'imu': PackedMessage(imu_prototype, messages.IMU_FIELDS),
            'actuators': PackedMessage(messages.actuators_prototype(), messages.ACTUATOR_FIELDS),
            'suspension': PackedMessage(messages.suspension_prototype(),
                                        messages.SUSPENSION_FIELDS),
        } if self._full_vehicle is None else {
            key: PackedMessage(prototype, fields)
            for key, (prototype, fields) in self._full_vehicle.prototypes.items()}
        # The robot model, latched as robot_state_publisher expects: a late subscriber gets it.
        self._pub['robot_description'] = self.create_publisher(
            String, 'robot_description',
            QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL))
        lateral_type = (Imu if self._settings['input.lateral_acceleration_type'] == 'imu'
                        else AccelStamped)
        # Sensor-data QoS (best effort, volatile) with a queue deep enough for the samples that
        # arrive between two ticks: the stepping thread takes them in a batch at each tick.
        self._input_qos = QoSProfile(
            history=qos_profile_sensor_data.history,
            depth=self._settings['input.queue_depth'],
            reliability=qos_profile_sensor_data.reliability,
            durability=qos_profile_sensor_data.durability)
        # Actuator commands: reliable (a controller's commands are not to be dropped; a
        # best-effort publisher does not match), as deep as the inputs.
        self._command_qos = QoSProfile(depth=self._settings['input.queue_depth'],
                                       reliability=ReliabilityPolicy.RELIABLE)
        commands = [(COMMAND_TOPICS[name], JointState, COMMAND_TOPICS[name], self._command_qos)
                    for name in self._actuators.enabled]
        kinds = {'road_profile': JointState, 'road_speed': TwistStamped}
        excitation = [(topic, kinds.get(topic, lateral_type)) for topic in self.session.topics
                      if topic not in self.session.command_topics]
        self._inputs = DirectInputs(self, [
            *((topic, kind, topic, self._input_qos) for topic, kind in excitation),
            *commands,
        ])
        self._gate = None
        if self._lockstep_ns is not None:
            self._gate = LockstepGate(self.session.command_topics,
                                      self._settings['lockstep.period_s'],
                                      self._settings['lockstep.inputs_start_s'])
            self._clock_pub = self.create_publisher(
                Clock, '/clock', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._start_recording()
        self._publish_robot_description()
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._tick_count = 0
        self._subscribed = {}   # each output's subscribers, counted every few ticks
        self._was_rolled_over = False
        markers_hz = self._settings['markers_rate_hz']
        publish_hz = self._settings['publish_rate_hz']
        self._markers_every = max(1, round(publish_hz / markers_hz)) if markers_hz > 0 else 0
        # Subscribers are counted about ten times a second, not on every tick: a new subscriber
        # gets its first message within 0.1 s.
        self._count_subscribers_every = max(1, round(publish_hz / 10.0))
        self._diagnostics = SimulationDiagnostics()
        self.create_timer(self._settings['diagnostics_period_s'], self._publish_diagnostics)
        # The stepping loop runs in its own thread, not on an executor timer, and takes the inputs
        # itself (DirectInputs): each executor wake costs about 0.4 ms of rclpy bookkeeping, as
        # much as the simulation itself. It waits on the node clock: a jump callback wakes it on
        # each /clock message under use_sim_time.
        self._period_s = 1.0 / publish_hz
        self._stop = threading.Event()
        # The loop stops on destroy_node or on the context's shutdown; it does not poll
        # Context.ok(), which takes the context's lock (held while shutdown destroys the nodes).
        self.context.on_shutdown(self._stop.set)
        self._jump_handle = self.get_clock().create_jump_callback(
            JumpThreshold(min_forward=Duration(nanoseconds=1), min_backward=None,
                          on_clock_change=True),
            post_callback=lambda jump: self._inputs.wake())
        if vehicle_source is None:
            overridden = any(n.startswith('vehicle.') for n in self._parameter_overrides)
            vehicle_source = 'parameter overrides' if overridden else 'defaults'
        self.get_logger().info(
            f'vehicle from {vehicle_source}; {describe_model(options, self.session)}, step '
            f'{self._settings["integration.step_s"] * 1e3:g} ms '
            f'({self._stepping_description(options)}), publishing at {publish_hz:g} Hz in frame '
            f'"{self._settings["frame_id"]}"'
        )
        if importlib.util.find_spec('tf2_msgs') is None:
            self.get_logger().info(
                'TF is not published here (tf2_msgs is not importable): in a ROS installation, '
                'robot_state_publisher on robot_description and joint_states gives it')
        self._loop = threading.Thread(target=self._run, name='sim_node_loop', daemon=True)
        self.recording.write_from(self._loop)
        self._loop.start()

    # --- parameters ---------------------------------------------------------------------------
    def _refuse_while_starting(self, params):
        """Refuse a parameter change while the node is starting (`starting`): none is applied."""
        if self.starting is None:
            return SetParametersResult(successful=True)
        names = ', '.join(p.name for p in params)
        return SetParametersResult(
            successful=False, reason=f'refused ({names}): sim_node is {self.starting.doing}; '
                                     'set it once the simulation runs')

    def _stepping_description(self, options):
        """Return the input hold, and a nonlinear model's method (`integration.*`)."""
        hold = self._settings['integration.hold']
        if options.kind != 'nonlinear':
            return hold
        return f'{hold}, {self._settings["integration.method"]}'

    def _load_settings(self):
        self._settings = {name: self.get_parameter(name).value for name in self._node_specs}
        for name, value in self._settings.items():
            self._node_specs[name].check(value)

    def _vehicle_from_parameters(self, overrides=None):
        """Return (vehicle, options) of the parameters with `overrides` (name -> value)."""
        values = {name: parameter.value for name, parameter in self._parameters.items()
                  if name.startswith(_REBUILD_PREFIXES)}
        values.update({name: value for name, value in (overrides or {}).items()
                       if name.startswith(_REBUILD_PREFIXES)})
        return vehicle_from_flat(values)

    def _validate_parameters(self, params):
        """
        Accept a change only if everything it implies can be done: a rebuild is made here.

        The rebuilt model, discretisation and roll-centre table are built on the executor
        thread, outside the stepping thread's lock, and kept for `_apply_parameters` to swap in;
        any failure refuses the change with its reason and the old model goes on.
        """
        self._pending = None
        overrides = {p.name: p.value for p in params}
        try:
            for name, value in overrides.items():
                if name in self._node_specs:
                    self._node_specs[name].check(value)
            if any(n.startswith(_REBUILD_PREFIXES) for n in overrides):
                self._pending = (overrides, self._prepare(*self._vehicle_from_parameters(
                    overrides)))
        except TablePairIncomplete as exc:
            # One list of a table set without the other (`ros2 param load` sets them one at a
            # time): taken, and held from the model until the other makes the pair whole.
            if not all(name in _TABLE_PARAMETERS for name in overrides):
                return self._refused(overrides, exc)
            reason = f'held until the pair is whole, the model goes on unchanged: {exc}'
            self.get_logger().info(f'parameter change {overrides} {reason}')
            return SetParametersResult(successful=True, reason=reason)
        except (ParameterError, ConvergenceError, ValueError, TypeError,
                ArithmeticError) as exc:
            return self._refused(overrides, exc)
        return SetParametersResult(successful=True)

    def _refused(self, overrides, exc):
        reason = f'refused, the node goes on unchanged: {exc}'
        self.get_logger().warning(f'parameter change {overrides} {reason}')
        return SetParametersResult(successful=False, reason=reason)

    def _apply_parameters(self, params):
        names = [p.name for p in params]
        built = None
        if any(n.startswith(_REBUILD_PREFIXES) for n in names):
            pending = self._pending
            current = {p.name: p.value for p in params}
            built = pending[1] if pending is not None and pending[0] == current else None
            if built is None:
                try:
                    built = self._prepare(*self._vehicle_from_parameters())
                except TablePairIncomplete as exc:
                    self.held_tables = str(exc)   # the model goes on; /diagnostics says so
            if built is not None:
                self.held_tables = ''
        self._pending = None
        with self._lock:
            for name in names:
                if name in self._settings:
                    self._settings[name] = self.get_parameter(name).value
            self.session.max_substeps = self._settings['integration.max_substeps_per_tick']
            self.session.limits = self._input_limits()
            if self.recording.active:
                self._record_parameters()
            if built is not None:
                self.session.install(built, keep_state=True)
                self.get_logger().info(f'model rebuilt for {", ".join(names)}')
                self._publish_robot_description()

    # --- model --------------------------------------------------------------------------------
    def _publish_robot_description(self):
        """Publish the URDF of the current vehicle (latched; again after each rebuild)."""
        imu = self._imu if self._imu.rate_hz > 0.0 else None
        if self._full_vehicle is not None:
            text = full_vehicle_urdf(self.session.model, self._settings['frame_id'], imu)
        else:
            text = urdf(self.session.model.params, self._settings['frame_id'], imu)
        self._publish_message('robot_description', String(data=text), self._now_ns())

    def _prepare(self, vehicle, options):
        """Build the model for these parameters with the node's step and limits (may raise)."""
        return model_from_parameters(self._settings, vehicle, options,
                                     actuators=self._actuators)

    def _input_limits(self):
        return InputLimits.from_parameters(self._settings)

    def _now_ns(self):
        """Return the node clock, ns: lockstep's, /clock under use_sim_time, else the system's."""
        if self._lockstep_ns is not None:
            return self._lockstep_ns
        clock = self.get_clock()
        if clock.ros_time_is_active:
            return clock.now().nanoseconds
        # rcl's ROS clock without a time source reads CLOCK_REALTIME; time.time_ns reads the
        # same clock without building an rclpy Time, several times a tick.
        return time.time_ns()

    def _now_s(self):
        """Return the node clock, s (the float the session is given: ns * 1e-9)."""
        return self._now_ns() * 1e-9

    # --- inputs -------------------------------------------------------------------------------
    def _reject(self, topic, checked):
        """Log a batch's rejected samples: one line per topic and reason every 5 s at most."""
        for i in np.flatnonzero(~checked.accepted):
            key = (topic, checked.reason_name(i))
            wall = time.monotonic()
            if wall - self._warned.get(key, -math.inf) > 5.0:
                self._warned[key] = wall
                self.get_logger().warning(
                    f'rejected {topic} sample ({checked.rejection(i)}); counted on /diagnostics')

    def _take_inputs(self):
        """
        Take, record and offer every input message waiting to the session (stepping thread).

        In lockstep they are held by the gate until their period (`_release_inputs`).
        """
        taken = {}
        for entry, msg, data in self._inputs.take():
            taken.setdefault(entry, []).append((msg, data))
        if self._gate is not None:
            for entry, items in taken.items():
                self._gate.hold(entry.key, [stamp_to_s(msg.header.stamp) for msg, _ in items],
                                [(entry, msg, data) for msg, data in items])
            return
        self._offer(taken)

    def _release_inputs(self, start_s):
        """Offer what the lockstep period from `start_s` needs, in the order of the topics."""
        released = self._gate.release(start_s)
        taken = {}
        for topic in self.session.topics:
            for entry, msg, data in released.get(topic, ()):
                taken.setdefault(entry, []).append((msg, data))
        self._offer(taken)

    def _offer(self, taken):
        """Record and offer {input: [(message, bytes)]} to the session now."""
        if not taken:
            return
        with self._lock:
            now_ns = self._now_ns()   # one clock reading per batch
            for entry, items in taken.items():
                # Recorded at the clock reading the session accepts them at: the replay offers
                # them to its own session at the same reading, in the same order.
                for msg, data in items:
                    self.recording.received(entry.key, msg, data, now_ns)
                batch = session_batch(self.session, entry.key, [msg for msg, _ in items],
                                      entry.type_name)
                checked = self.session.offer_batch(batch, now_ns * 1e-9)
                if not checked.accepted.all():
                    self._reject(entry.key, checked)

    # --- services -----------------------------------------------------------------------------
    def _on_reset(self, request, response):
        with self._lock:
            self.session.reset()
            time_s = self.session.sim.time_s
            self._record_event('reset')
        response.success = True
        done = self.session.reset_note or 'state reset to the static equilibrium for the inputs'
        response.message = f'{done} at t = {time_s:.6f} s'
        self.get_logger().info(response.message)
        return response

    def _on_pause(self, request, response):
        with self._lock:
            self.session.paused = bool(request.data)
            self._record_event('pause' if request.data else 'resume')
        response.success = True
        response.message = 'paused' if request.data else 'running'
        return response

    # --- stepping and outputs -----------------------------------------------------------------
    def outputs(self):
        """Return the session's named outputs now (see SimulationSession.outputs)."""
        with self._lock:
            return self.session.outputs()

    def _run(self):
        """Take inputs and tick at publish_rate_hz on the node clock until stopped."""
        if self._gate is not None:
            return self._guarded(self._run_lockstep)
        return self._guarded(self._run_real_time)

    def _guarded(self, loop):
        """Run the stepping loop; report an unexpected error instead of dying silently."""
        try:
            loop()
        except RCLError as exc:
            if self.context.ok() and not self._stop.is_set():
                self._fail(exc)
            # Else the context was shut down under the wait: the node is stopping.
        except Exception as exc:   # noqa: B902 - the stepping thread must never die silently
            self._fail(exc)

    def _run_lockstep(self):
        """
        Step one control period at a time, each once the gate opens (engine.lockstep).

        First, holding the clock at lockstep.start_time_s: wait until every awaited topic has a
        publisher, and lockstep.settle_s more. Each period's outputs (the last tick's) and then
        /clock go out before its inputs are waited for.
        """
        gate, settings = self._gate, self._settings
        period_ns = s_to_ns(settings['lockstep.period_s'])
        end_ns = s_to_ns(settings['lockstep.end_time_s'])
        settle_until, warned = None, time.monotonic()
        since = time.monotonic()
        while not self._stop.is_set():
            self._publish_clock()
            self._take_inputs()
            absent = [name for name in map(self.resolve_topic_name, gate.topics)
                      if not self.count_publishers(name)]
            self._awaiting = (absent, since) if absent else None
            if not absent and settle_until is None:
                settle_until = time.monotonic() + settings['lockstep.settle_s']
            if settle_until is not None and time.monotonic() >= settle_until:
                break
            if absent and time.monotonic() - warned > 5.0:
                warned = time.monotonic()
                self.get_logger().info(f'lockstep: waiting for publishers on '
                                       f'{", ".join(absent)} before the first period')
            time.sleep(0.05)
        warned = -math.inf
        with self._lock:
            self._on_tick(self._lockstep_ns)
        while not self._stop.is_set():
            self._publish_clock()
            start_s = self._lockstep_ns * 1e-9
            deadline = time.monotonic() + settings['lockstep.timeout_s']
            while not self._stop.is_set():
                self._take_inputs()
                missing = gate.missing(start_s)
                if not missing:
                    break
                if time.monotonic() >= deadline:
                    gate.timed_out(missing)
                    if time.monotonic() - warned > 5.0:
                        warned = time.monotonic()
                        self.get_logger().warning(
                            f'lockstep: the period from t = {start_s:.6f} s went on without '
                            f'{", ".join(missing)} after lockstep.timeout_s = '
                            f'{settings["lockstep.timeout_s"]:g} s (counted on /diagnostics)')
                    break
                self._inputs.wait(0.01)
            if self._stop.is_set():
                break
            self._release_inputs(start_s)
            with self._lock:
                self._lockstep_ns += period_ns
                gate.periods += 1
                self._on_tick(self._lockstep_ns)
                if end_ns and self._lockstep_ns >= end_ns:
                    self._publish_clock()
                    self.recording.close()
                    self.get_logger().info(
                        f'lockstep: lockstep.end_time_s = {settings["lockstep.end_time_s"]:g} s '
                        f'reached after {gate.periods} periods; stopping')
                    self.finished = True
                    return

    def _publish_clock(self):
        """Publish /clock at the lockstep time."""
        msg = Clock()
        messages.ns_to_stamp(self._lockstep_ns, msg.clock)
        self._clock_pub.publish(msg)

    def _run_real_time(self):
        """Take inputs and tick at publish_rate_hz on the node clock until stopped."""
        clock = self.get_clock()
        next_tick = None
        tighten_timer_slack()
        while not self._stop.is_set():
            self._take_inputs()
            now_ns = self._now_ns()
            now = now_ns * 1e-9
            # (1 us of slack: a /clock stepped at exactly the publish period must tick on
            # every step, whatever the rounding of the accumulated tick times.)
            if now > 0.0 and (next_tick is None or now >= next_tick - 1e-6):
                with self._lock:
                    self._on_tick(now_ns)
                next_tick = (now if next_tick is None else next_tick) + self._period_s
                if next_tick <= now:
                    # Late: realign to the clock instead of bursting ticks to catch up.
                    next_tick = now + self._period_s
            if clock.ros_time_is_active:
                # Driven by /clock (its jump callback wakes the wait): take each input as it
                # comes, as a simulator may interleave inputs and clock in any way.
                self._inputs.wait(0.05)
            else:
                # Real time: sleep to the next tick and take the inputs in a batch then; a
                # wake per message would cost more than the simulation. (A plain sleep, at
                # most 50 ms, costs half of an Event.wait per wake; destroy_node waits it out.)
                remaining = next_tick - self._now_s() if next_tick is not None else 0.01
                time.sleep(min(max(remaining, 0.0), 0.05))

    def _fail(self, exc):
        """Stop on an unexpected error in the stepping thread: ERROR on /diagnostics, exit 1."""
        self.failure = f'{type(exc).__name__}: {exc}'
        self.get_logger().error(
            f'the simulation has stopped on an unexpected error ({self.failure}); sim_node '
            f'exits with 1\n{traceback.format_exc()}')
        try:
            with self._lock:
                self._publish_diagnostics_locked()
            self._pub['diagnostics'].wait_for_all_acked(Duration(seconds=1.0))
        except Exception as second:   # noqa: B902 - report both, and still exit
            self.get_logger().error(f'could not publish the ERROR diagnostics: {second!r}')

    def destroy_node(self):
        """Stop the stepping loop, then destroy the node."""
        loop = getattr(self, '_loop', None)   # absent if construction failed
        if loop is not None:
            self._stop.set()
            self._inputs.wake()
            if loop.is_alive() and loop is not threading.current_thread():
                loop.join(timeout=2.0)
        lock = getattr(self, '_lock', None)
        if lock is not None and getattr(self, 'recording', None) is not None:
            with lock:
                self.recording.close()
        inputs = getattr(self, '_inputs', None)
        if inputs is not None and (loop is None or not loop.is_alive()):
            inputs.destroy()
        return super().destroy_node()

    def _on_tick(self, now_ns):
        """Step the session to the clock reading `now_ns` and publish its outputs."""
        session = self.session
        starting = not session.started
        if now_ns <= 0:
            return  # a ROS clock at zero: sim time not yet received
        session.tick(now_ns * 1e-9)
        if starting:
            self._diagnostics.clock_s = now_ns * 1e-9
        self._publish(session.sim.time_ns, now_ns)

    def _publish(self, stamp_ns, now_ns):
        """
        Publish the state outputs stamped `stamp_ns`, recorded at the tick's clock `now_ns`.

        A topic nobody subscribes to is neither packed nor sent (unless recording).
        """
        session = self.session
        y = self._outputs = session.outputs()   # LTR and lift-off feed /diagnostics too
        preview = self._preview = self._look_ahead()
        stamp_s = ns_to_s(stamp_ns)
        lift_off = y['tyre_lift_off']
        session.count_tick_contacts(y, stamp_s)
        self._lift_offs += lift_off
        if y['rolled_over'] != self._was_rolled_over:
            self._was_rolled_over = y['rolled_over']
            if y['rolled_over']:
                self.get_logger().error(
                    f'the vehicle has rolled over at t = {stamp_s:.3f} s: its state stays there '
                    '(ERROR on /diagnostics) until ~/reset')
        # First what a rollover warning or a controller acts on (the forces, the load transfer,
        # the body's state, the IMU and the springs), then the rest: each publish with a
        # subscriber (or recording) costs 60-85 us, so the order is the outputs' latency.
        if self._full_vehicle is not None:
            first, then = self._full_vehicle.values(
                y, self._settings['rollover.ltr_warning_threshold'], session.contact_counts(),
                preview)
        else:
            first, then = self._roll_plane_values(y, lift_off, preview)
        self._publish_ticks(first, then, y, stamp_ns, now_ns, self.recording.active)

    def _look_ahead(self):
        """
        Return the look-ahead from the state now (`SimulationSession.preview`), or None.

        A linear model's at every tick, a nonlinear one's every
        `rollover.nonlinear_preview_period_s`; while nothing takes `load_transfer` (no
        subscriber, no recording) only /diagnostics reads it, and once a diagnostics period is
        enough.
        """
        settings = self._settings
        horizon_s = settings['rollover.preview_horizon_s']
        if horizon_s <= 0.0:
            return None
        period = (settings['rollover.nonlinear_preview_period_s'] if self.session.built.nonlinear
                  else 0.0)
        if not (self.recording.active or self._subscribed.get('load_transfer', True)):
            period = max(period, settings['diagnostics_period_s'])
        return self.session.preview(horizon_s, settings['rollover.preview_points'],
                                    settings['rollover.preview_inputs'] == 'extrapolated',
                                    period)

    def _roll_plane_values(self, y, lift_off, preview):
        """Return (first, then): the roll plane's (key, value function, arguments) of a tick."""
        session = self.session
        rc = (y['roll_centre_y_m'], y['roll_centre_z_m'])
        first = [
            ('forces', messages.forces_values, (y,)),
            ('load_transfer', messages.load_transfer_values,
             (y['load_transfer_ratio'], self._settings['rollover.ltr_warning_threshold'],
              lift_off, preview)),
            ('sprung_odom', messages.odometry_values, (y, 'sprung')),
        ]
        then = [
            ('suspension', spring_compressions, (session.model, y)),
            ('unsprung_odom', messages.odometry_values, (y, 'unsprung')),
            ('sprung_accel', messages.acceleration_values, (y, 'sprung')),
            ('unsprung_accel', messages.acceleration_values, (y, 'unsprung')),
            ('roll_centre', messages.point_values, rc),
            ('joint_states', joint_positions, (session.model.geometry, y)),
            ('tyre_contact', messages.tyre_contact_values, (y, session.contact_counts())),
        ]
        if session.sim.actuation is not None:
            then.append(('actuators', messages.actuators_values, (session.sim.stepper.u,)))
        return first, then

    def _publish_ticks(self, first, then, y, stamp_ns, now_ns, recording):
        """Publish a tick's outputs: `first`, the IMU's samples, `then`, the markers."""
        session = self.session
        stamp_s = ns_to_s(stamp_ns)
        pub = self._pub
        if self._tick_count % self._count_subscribers_every == 0:
            self._subscribed = {key: p.get_subscription_count() > 0 for key, p in pub.items()}
        self._publish_values(first, stamp_ns, now_ns, recording)
        imu_samples = session.take_imu_samples()
        if imu_samples and (recording or self._subscribed['imu']):
            packed = self._packed['imu']
            for sample_ns, rate, force in imu_samples:
                data = packed.pack(sample_ns, (*rate.tolist(), *force.tolist()))
                pub['imu'].publish(data)
                self.recording.published('imu', data, now_ns)
        self._publish_values(then, stamp_ns, now_ns, recording)
        self._tick_count += 1
        if (self._markers_every and self._tick_count % self._markers_every == 0
                and self._full_vehicle is None and (recording or self._subscribed['markers'])):
            drawing = roll_plane_drawing(self.session.model, y, self.session.sim.stepper.u)
            self._publish_message('markers', messages.roll_plane_markers(
                self._settings['frame_id'], stamp_s, drawing), now_ns)
        self.recording.flush_if_due(stamp_s)

    def _publish_values(self, values, stamp_ns, now_ns, recording):
        """Pack, publish and record each (key, value function, arguments) someone takes."""
        for key, value_of, args in values:
            if recording or self._subscribed[key]:
                data = self._packed[key].pack(stamp_ns, value_of(*args))
                self._pub[key].publish(data)
                self.recording.published(key, data, now_ns)

    # --- recording ----------------------------------------------------------------------------
    def _start_recording(self):
        sensor = qos_yaml(reliable=False, depth=self._settings['input.queue_depth'])
        reliable = qos_yaml(reliable=True, depth=10)
        latched = qos_yaml(reliable=True, depth=1, transient_local=True)
        imu = qos_yaml(reliable=True, depth=self._pub['imu'].qos_profile.depth)
        special = {'robot_description': latched, 'imu': imu}
        topics = [(key, pub.topic_name, pub.msg_type, special.get(key, reliable))
                  for key, pub in self._pub.items()]
        command = qos_yaml(reliable=True, depth=self._settings['input.queue_depth'])
        topics += [(sub.key, sub.topic_name, sub.msg_type,
                    command if sub.key in self.session.command_topics else sensor)
                   for sub in self._inputs]
        self.recording = SessionRecorder(self._settings, topics, self.get_logger())
        self._record_parameters()

    def _record_parameters(self):
        names = self.list_parameters([], 0).names
        self.recording.parameters(
            self.get_fully_qualified_name(), self.get_clock().now().nanoseconds,
            {name: self.get_parameter(name).value for name in sorted(names)})

    def _record_event(self, kind):
        """Record a reset, pause or resume in its place among the messages, for the replay."""
        self.recording.event(kind, self._now_ns(), self.session.sim.time_ns)

    def _publish_message(self, key, msg, now_ns):
        """Publish a message built now and record the same bytes, logged at `now_ns`."""
        data = serialize(msg)
        self._pub[key].publish(data)
        self.recording.published(key, data, now_ns)

    # --- diagnostics --------------------------------------------------------------------------
    def _publish_diagnostics(self):
        with self._lock:
            self._publish_diagnostics_locked()

    def _publish_diagnostics_locked(self):
        now_ns = self._now_ns()
        awaiting = self._awaiting   # the stepping thread's, read once
        report = self._diagnostics.report(
            self, self.session, self._inputs, self._settings, self.recording, now_ns * 1e-9,
            self._outputs, self._lift_offs, self.failure, self._gate,
            awaiting=(None if awaiting is None else
                      (awaiting[0], time.monotonic() - awaiting[1])), held=self.held_tables,
            preview=self._preview)
        self._publish_message('diagnostics', report, now_ns)


def describe_model(options, session=None) -> str:
    """Say which model the options (and the `session`'s vehicle) choose, for the start-up log."""
    if session is not None and session.built.full_vehicle:
        vehicle = session.model.vehicle
        road = (f'the road under every wheel ({", ".join(vehicle.wheel_names)})'
                if session.road_speed_m_per_s is None else
                f'the front tracks at {session.road_speed_m_per_s:g} m/s')
        count = len(vehicle.axles)
        kind = ('nonlinear full vehicle (tyres leave the road; rollover is terminal)'
                if session.built.nonlinear else 'linear full vehicle')
        return (f'{kind} on {count} axle{"s" if count != 1 else ""} '
                f'({", ".join(vehicle.axle_names)}), {session.model.n_coordinates} DOF, {road}')
    if options.kind == 'nonlinear':
        return 'nonlinear 5-DOF rigid-rod model (tyres leave the road; rollover is terminal)'
    moment = 'with' if options.overturning_moment else 'without'
    return f'linear {options.dof}-DOF model {moment} the overturning moment'


def help_text() -> str:
    """Compose --help: usage, topics and every parameter with default, unit and range."""
    lines = [
        'usage: ros2 run panhard_ros sim_node [--ros-args --params-file FILE -p NAME:=VALUE ...]',
        '',
        'Integrates the roll-plane model of a Panhard-rod beam axle in real time (or on /clock',
        'under use_sim_time) from road_profile (sensor_msgs/JointState) and lateral_acceleration',
        '(geometry_msgs/AccelStamped or sensor_msgs/Imu); publishes sprung/ and unsprung/',
        'odometry and acceleration, roll_centre, forces, load_transfer, tyre_contact, markers,',
        'joint_states, imu (sensor_msgs/Imu), actuators, robot_description',
        'and /diagnostics; with actuator.* on, takes panhard_rod_command and anti_roll_command',
        '(sensor_msgs/JointState);',
        'services ~/reset and ~/pause. Shipped vehicles: share/panhard_ros/config/*.yaml.',
        'A params file listing vehicle.axles runs a full vehicle (several axles, pitch): it',
        'declares vehicle.*, axle.<name>.*, bogie.<name>.* and payload.<name>.* instead of the',
        'roll-plane vehicle below, takes longitudinal_acceleration too and publishes each',
        "axle's topics (doc/parameters.md, doc/ros_interface.md).",
        'Exit codes: 0 on SIGINT/SIGTERM, 2 on bad parameters, 1 if the simulation fails.',
        '',
        'parameters (default unit, range or choices: description; others may be set at run time):',
    ]
    return '\n'.join(lines + help_lines(PARAMETERS))


def main(args=None):
    """Run `ros2 run panhard_ros sim_node`: 0 on a signal, 2 on bad parameters, 1 on a failure."""
    source = vehicle_source(sys.argv if args is None else args)

    def make_node():
        return SimNode(vehicle_source=source, prepare_in_background=True)
    return run_node('sim_node', make_node, args,
                    errors=(ValueError, ConvergenceError), done=lambda node: node.finished,
                    failure=lambda node: node.failure, help_text=help_text, full_vehicle=True,
                    restore_signals=False)


if __name__ == '__main__':
    sys.exit(main())
