"""
Parameters of the full vehicle: a body on N beam axles, optional walking-beam bogies, payloads.

A full-vehicle file is a ROS 2 parameters file (or a plain mapping) whose `vehicle` section names
its axles; every axle, payload and bogie has a section of its own under `axle`, `payload` and
`bogie`, so that each value is one ROS parameter (`axle.front.x_m`):

    vehicle: {axles: [front, rear1, rear2], bogies: [tandem], payloads: [a1, a2],
              sprung_mass_kg: 7200.0, ...}
    axle: {front: {x_m: 3.757, ...}, rear1: {...}, rear2: {...}}
    bogie: {tandem: {axles: [rear1, rear2], ...}}
    payload: {a1: {mass_kg: 2000.0, x_m: -1.0, ...}, a2: {...}}
    model: {kind: linear}

Axes: x forward, y left, z up (REP 103), from the point on the road under the chassis's own cg
(the body without payloads) in the reference pose, where every spring and tyre is at its free
length; gravity then settles the vehicle. Axles are listed front to back. Each field carries its
unit, meaning, source and range (`setting`), as the roll-plane parameters do, and is checked when
loaded; a bad value raises ParameterError naming it (`axle.rear1.x_m = ...`).
"""

from dataclasses import dataclass, field, fields, replace
import math
import re
from typing import Any, Mapping, Tuple

from .parameters import _coerce as coerce_section
from .parameters import (
    from_flat, from_mapping, load_file, ModelOptions, names_list, PanhardRodGeometry,
    ParameterError,
    ParameterSpec, schema_specs, setting, validate, VehicleParameters,
)

_POS = {'low': 0.0, 'low_open': True}
_NONNEG = {'low': 0.0}
NAME_PATTERN = re.compile(r'^[a-z][a-z0-9_]*$')
LATERAL_LOCATIONS = ('panhard_rod', 'lateral_spring')
# The fields only one kind of lateral location has: a file sets them for that kind alone.
LOCATION_FIELDS = {
    'panhard_rod': ('rod_axle_half_track_m', 'rod_body_half_track_m', 'rod_installation_angle_rad',
                    'rod_axle_end_side'),
    'lateral_spring': ('lateral_stiffness_n_per_m', 'lateral_damping_n_s_per_m'),
}


@dataclass(frozen=True)
class BodyParameters:
    """The body (chassis, cab and bed as one rigid mass, without payloads), SI units."""

    sprung_mass_kg: float = setting(7200.0, 'kg', 'body mass without payloads',
                                    'seeds 001/002, Table 1 (mass of the truck)', **_POS)
    sprung_roll_inertia_kg_m2: float = setting(
        4608.0, 'kg m^2', 'body roll inertia about its cg',
        'assumed: not in Table 1; 7200 kg x (0.8 m)^2', **_POS)
    sprung_pitch_inertia_kg_m2: float = setting(
        100000.0, 'kg m^2', 'body pitch inertia about its cg',
        'seeds 001/002, Table 1 (truck pitch moment of inertia)', **_POS)
    sprung_roll_pitch_product_kg_m2: float = setting(
        0.0, 'kg m^2', "the body's inertia tensor element J_xy about its cg (-sum m x y)",
        'assumed: 0, a body symmetric about its centre plane')
    sprung_cg_height_m: float = setting(
        1.3, 'm', 'body cg above the road in the reference pose',
        'assumed: not in Table 1', **_POS)
    sprung_cg_lateral_offset_m: float = setting(
        0.0, 'm', 'body cg left of the centre plane', 'assumed: a symmetric body',
        low=-0.5, high=0.5)
    pitch_centre_height_m: float = setting(
        0.5, 'm', "height at which the axles' longitudinal links take the body's longitudinal "
        'inertia force (the pitch moment of a longitudinal acceleration acts about it)',
        'assumed: at the axle centres, as leaf springs carry it', **_NONNEG)
    gravity_m_per_s2: float = setting(9.81, 'm/s^2', 'gravitational acceleration',
                                      'as the roll-plane vehicles', **_POS)

    def __post_init__(self):
        validate(self)


@dataclass(frozen=True)
class AxleParameters(PanhardRodGeometry):
    """One beam axle: its place, its mass, its springs, dampers and tyres, its lateral link."""

    x_m: float = setting(0.0, 'm', "axle centre ahead of the chassis's cg (+ forward)",
                         'user', low=-30.0, high=30.0)
    unsprung_mass_kg: float = setting(653.0, 'kg', 'axle mass with its wheels', 'user', **_POS)
    unsprung_roll_inertia_kg_m2: float = setting(
        367.3, 'kg m^2', 'axle roll inertia about its cg', 'user', **_POS)
    spring_rate_n_per_m: float = setting(797.3e3, 'N/m', 'suspension spring rate, each side',
                                         'user', **_POS)
    damping_n_s_per_m: float = setting(5.9e3, 'N s/m', 'suspension damping, each side',
                                       'user', **_NONNEG)
    tyre_vertical_stiffness_n_per_m: float = setting(
        2200e3, 'N/m', 'tyre vertical stiffness, each side', 'user', **_POS)
    tyre_vertical_damping_n_s_per_m: float = setting(
        800.0, 'N s/m', 'tyre vertical damping, each side', 'user', **_NONNEG)
    tyre_lateral_stiffness_n_per_m: float = setting(
        1980e3, 'N/m', 'tyre lateral stiffness, each side', 'user', **_POS)
    tyre_lateral_damping_n_s_per_m: float = setting(
        0.0, 'N s/m', 'tyre lateral damping, each side', 'user', **_NONNEG)
    half_spring_track_m: float = setting(0.5, 'm', 'half spring track a_s', 'user', **_POS)
    half_damper_track_m: float = setting(0.55, 'm', 'half damper track a_d', 'user', **_POS)
    half_tyre_track_m: float = setting(0.9, 'm', 'half tyre track b', 'user', **_POS)
    unsprung_cg_height_m: float = setting(0.5, 'm', 'axle cg above the road, reference pose',
                                          'user', **_POS)
    spring_top_height_m: float = setting(
        1.0, 'm', "height above the road of the springs' and dampers' body-side ends, reference "
        "pose (the nonlinear model's springs and dampers act along the line from there to the "
        'axle, their axle-side ends at the axle cg height)', 'user', **_POS)
    tyre_friction_coefficient: float = setting(
        1.0, '-', "road-tyre friction coefficient: a tyre's lateral force is at most this times "
        'its elastic load (nonlinear model; 0: no limit)', 'assumed: a dry road, as the '
        'roll-plane vehicles', low=0.0, high=5.0)
    bump_stop_clearance_m: float = setting(
        0.05, 'm', 'spring compression beyond its design-pose length at which the bump stop '
        'engages (nonlinear model)', 'assumed: a typical jounce clearance', **_POS)
    bump_stop_stiffness_n_per_m: float = setting(
        0.0, 'N/m', 'bump stop stiffness, each side (nonlinear model; 0: no stop)', 'user',
        **_NONNEG)
    rebound_stop_clearance_m: float = setting(
        0.05, 'm', 'spring extension beyond its design-pose length at which the rebound stop '
        'engages (nonlinear model)', 'assumed: a typical rebound clearance', **_POS)
    rebound_stop_stiffness_n_per_m: float = setting(
        0.0, 'N/m', 'rebound stop stiffness, each side (nonlinear model; 0: no stop)', 'user',
        **_NONNEG)
    lateral_location: str = setting(
        'panhard_rod', '', 'what locates the axle laterally: a rigid Panhard rod, or a lateral '
        'spring and damper between axle and body (leaf springs)', 'user',
        choices=LATERAL_LOCATIONS)
    rod_above_unsprung_cg_m: float = setting(
        0.1, 'm', "the lateral link's height above the axle cg: the rod's axle-end joint E, "
        'or where the lateral spring acts', 'user')
    rod_axle_half_track_m: float = setting(
        0.35, 'm', 'lateral distance of the rod axle-end joint E from the axle centre e',
        'user', **_POS)
    rod_body_half_track_m: float = setting(
        0.35, 'm', "lateral distance of the rod body-end joint S from the body's centre plane c",
        'user', **_POS)
    rod_installation_angle_rad: float = setting(
        0.0, 'rad', 'angle of the rod (length e + c along it) from horizontal: S lies '
        "(e + c) sin a above E and the axle s (e + c)(1 - cos a) off the body's centre plane, "
        "on S's side", 'user',
        low=-math.radians(30), high=math.radians(30))
    rod_axle_end_side: str = setting('right', '', 'side (REP 103) of the rod axle-end joint E',
                                     'user', choices=('right', 'left'))
    lateral_stiffness_n_per_m: float = setting(
        0.0, 'N/m', 'lateral spring between axle and body (lateral_location lateral_spring)',
        'user', **_NONNEG)
    lateral_damping_n_s_per_m: float = setting(
        0.0, 'N s/m', 'lateral damper between axle and body (lateral_location lateral_spring)',
        'user', **_NONNEG)

    def __post_init__(self):
        validate(self)

    @property
    def centre_y_m(self) -> float:
        """
        Return the axle centre's lateral position in the reference pose.

        The body's centre plane is y = 0; a rod's body end S lies c from it, and its axle end E
        lies e from the axle centre, so an inclined rod of length e + c puts the axle off the
        body's plane by s L (1 - cos a0), as the roll-plane model places it.
        """
        if self.lateral_location != 'panhard_rod':
            return 0.0
        s = self.axle_end_sign
        return -s * self.rod_length_m * (1.0 - math.cos(self.rod_installation_angle_rad))

    @property
    def roll_centre_offset_m(self) -> Tuple[float, float]:
        """
        Return the axle's geometric roll centre (y, z) from its cg, axle axes, reference pose.

        Where the line of its lateral link crosses the body's centre plane: a Panhard rod's
        line (through E, inclined at the installation angle), a lateral spring's horizontal
        line at its height. (The roll plane's roll centre is the kinetostatic one, under load;
        for a level rod at rest the two are the same point.)
        """
        y0, z = self.centre_y_m, self.rod_above_unsprung_cg_m
        if self.lateral_location == 'panhard_rod':
            s, a0 = self.axle_end_sign, self.rod_installation_angle_rad
            # E at y0 + s e; along the rod, y changes by -s cos(a0) and z by sin(a0).
            z += (y0 + s * self.rod_axle_half_track_m) / (s * math.cos(a0)) * math.sin(a0)
        return 0.0 - y0, z

    @classmethod
    def from_roll_plane(cls, p: VehicleParameters, x_m: float = 0.0) -> 'AxleParameters':
        """Return the axle of a roll-plane vehicle, at `x_m` (its rigid Panhard rod)."""
        shared = {f.name: getattr(p, f.name) for f in fields(cls) if hasattr(p, f.name)}
        # The roll plane's spring tops: d1 = H - h_s above S.
        top = (p.unsprung_cg_height_m + p.rod_above_unsprung_cg_m
               + p.rod_length_m * math.sin(p.rod_installation_angle_rad)
               + p.sprung_cg_above_rod_m - p.sprung_cg_above_base_m)
        return cls(x_m=x_m, lateral_location='panhard_rod', spring_top_height_m=top, **shared)


@dataclass(frozen=True)
class PayloadParameters:
    """A payload fixed to the body: its mass, its cg and its size (a uniform box)."""

    mass_kg: float = setting(1000.0, 'kg', 'payload mass', 'user', **_POS)
    x_m: float = setting(0.0, 'm', "payload cg ahead of the chassis's cg", 'user',
                         low=-30.0, high=30.0)
    y_m: float = setting(0.0, 'm', 'payload cg left of the centre plane', 'user',
                         low=-5.0, high=5.0)
    z_m: float = setting(1.5, 'm', 'payload cg above the road, reference pose', 'user', **_POS)
    length_m: float = setting(0.0, 'm', 'payload length along x (0: a point mass)', 'user',
                              **_NONNEG)
    width_m: float = setting(0.0, 'm', 'payload width along y', 'user', **_NONNEG)
    height_m: float = setting(0.0, 'm', 'payload height along z', 'user', **_NONNEG)

    def __post_init__(self):
        validate(self)


@dataclass(frozen=True)
class BogieParameters:
    """A walking beam pivoted on the body, carrying two axles by their springs and dampers."""

    axles: tuple = setting((), '', 'the two axles it carries, front then rear', 'user')
    pivot_x_m: float = setting(0.0, 'm', "pivot ahead of the chassis's cg", 'user',
                               low=-30.0, high=30.0)
    beam_pitch_inertia_kg_m2: float = setting(
        50.0, 'kg m^2', 'pitch inertia of the beam about its pivot (its mass is in the body)',
        'user', **_POS)

    def __post_init__(self):
        object.__setattr__(self, 'axles', names_list('axles', self.axles))
        for f in fields(self):
            if f.name != 'axles':   # (a list of names, not of numbers)
                ParameterSpec.from_row(f.name, {'default': f.default, **f.metadata}).check(
                    getattr(self, f.name))


@dataclass(frozen=True)
class FullVehicleParameters:
    """A full vehicle: the body, its axles front to back, its bogies and its payloads."""

    body: BodyParameters = field(default_factory=BodyParameters)
    axle_names: Tuple[str, ...] = ()
    axles: Tuple[AxleParameters, ...] = ()
    bogie_names: Tuple[str, ...] = ()
    bogies: Tuple[BogieParameters, ...] = ()
    payload_names: Tuple[str, ...] = ()
    payloads: Tuple[PayloadParameters, ...] = ()

    def __post_init__(self):
        _validate_full_vehicle(self)

    @property
    def axle(self) -> dict:
        """Return the axles by name."""
        return dict(zip(self.axle_names, self.axles))

    @property
    def wheel_names(self) -> Tuple[str, ...]:
        """Return every wheel's name, axle by axle, left then right: `front_left`, ..."""
        return wheel_names_of(self.axle_names)

    def tyre_outputs(self, side: str) -> Tuple[str, ...]:
        """Return the vertical tyre forces' output names of one side, axle by axle."""
        return tuple(f'{a}_tyre_{side}' for a in self.axle_names)

    @property
    def gravity_m_per_s2(self) -> float:
        """Return the gravitational acceleration (the body's parameter), m/s^2."""
        return self.body.gravity_m_per_s2

    @property
    def wheelbase_m(self) -> float:
        """Return the distance from the first axle to the last."""
        return self.axles[0].x_m - self.axles[-1].x_m

    def axle_delays_s(self, speed_m_per_s: float) -> tuple:
        """Return each axle's delay behind the front one at a speed, s (the front's is 0)."""
        if not (math.isfinite(speed_m_per_s) and speed_m_per_s > 0.0):
            raise ValueError(f'speed_m_per_s = {speed_m_per_s!r}: must be positive and finite')
        front = self.axles[0].x_m
        return tuple((front - a.x_m) / speed_m_per_s for a in self.axles)

    def bogie_of(self, axle_name: str):
        """Return (bogie name, its parameters) carrying an axle, or None."""
        for name, bogie in zip(self.bogie_names, self.bogies):
            if axle_name in bogie.axles:
                return name, bogie
        return None

    def with_payloads(self, names, payloads) -> 'FullVehicleParameters':
        """Return this vehicle with other payloads."""
        return replace(self, payload_names=tuple(names), payloads=tuple(payloads))

    @classmethod
    def from_roll_plane(cls, p: VehicleParameters, x_m: float = 0.0,
                        name: str = 'axle') -> 'FullVehicleParameters':
        """Return a one-axle full vehicle with the roll-plane vehicle's body and axle."""
        axle = AxleParameters.from_roll_plane(p, x_m)
        a0 = p.rod_installation_angle_rad
        body = BodyParameters(
            sprung_mass_kg=p.sprung_mass_kg,
            sprung_roll_inertia_kg_m2=p.sprung_roll_inertia_kg_m2,
            sprung_cg_height_m=(p.unsprung_cg_height_m + p.rod_above_unsprung_cg_m
                                + axle.rod_length_m * math.sin(a0) + p.sprung_cg_above_rod_m),
            sprung_cg_lateral_offset_m=p.sprung_cg_lateral_offset_m,
            pitch_centre_height_m=p.unsprung_cg_height_m,
            gravity_m_per_s2=p.gravity_m_per_s2)
        return cls(body=body, axle_names=(name,), axles=(axle,))


def _check_name(kind, name, listed=()):
    """Raise ParameterError unless `name` is a name, once in `listed` (vehicle.`kind`)."""
    if not isinstance(name, str) or not NAME_PATTERN.match(name):
        raise ParameterError(f'vehicle.{kind}: {name!r} is not a name (lower case letters, '
                             'digits and _, starting with a letter)')
    if list(listed).count(name) > 1:
        raise ParameterError(f'vehicle.{kind} = {list(listed)}: a name is repeated')


def _validate_full_vehicle(v: FullVehicleParameters):
    if not v.axles:
        raise ParameterError('vehicle.axles = []: a full vehicle needs at least one axle')
    for kind, names, items in (('axles', v.axle_names, v.axles),
                               ('bogies', v.bogie_names, v.bogies),
                               ('payloads', v.payload_names, v.payloads)):
        if len(names) != len(items):
            raise ParameterError(f'vehicle.{kind}: {len(names)} names for {len(items)} entries')
        for name in names:
            _check_name(kind, name)
        if len(set(names)) != len(names):
            raise ParameterError(f'vehicle.{kind} = {list(names)}: a name is repeated')
    xs = [a.x_m for a in v.axles]
    pairs = zip(zip(v.axle_names, xs), zip(v.axle_names[1:], xs[1:]))
    for (front, x_front), (rear, x_rear) in pairs:
        if not x_rear < x_front:
            raise ParameterError(
                f'axle.{rear}.x_m = {x_rear} m: the axles are listed front to back, so it must '
                f'lie behind axle.{front}.x_m = {x_front} m')
    for name, a in zip(v.axle_names, v.axles):
        if a.unsprung_cg_height_m + a.rod_above_unsprung_cg_m <= 0.0:
            raise ParameterError(f'axle.{name}.rod_above_unsprung_cg_m = '
                                 f'{a.rod_above_unsprung_cg_m} m puts the link below the road')
        if a.spring_top_height_m <= a.unsprung_cg_height_m:
            raise ParameterError(
                f'axle.{name}.spring_top_height_m = {a.spring_top_height_m} m: the spring tops '
                f'must lie above the axle cg (unsprung_cg_height_m = {a.unsprung_cg_height_m} m)')
        if a.lateral_location == 'lateral_spring' and a.lateral_stiffness_n_per_m <= 0.0:
            raise ParameterError(
                f'axle.{name}.lateral_stiffness_n_per_m = {a.lateral_stiffness_n_per_m}: an axle '
                'located by a lateral spring needs a stiffness > 0')
        if abs(v.body.sprung_cg_lateral_offset_m) >= a.half_spring_track_m:
            raise ParameterError(
                f'vehicle.sprung_cg_lateral_offset_m = {v.body.sprung_cg_lateral_offset_m} m '
                f'lies outside axle.{name}.half_spring_track_m = {a.half_spring_track_m} m')
    carried = {}
    for name, bogie in zip(v.bogie_names, v.bogies):
        if len(bogie.axles) != 2:
            raise ParameterError(f'bogie.{name}.axles = {list(bogie.axles)}: a walking beam '
                                 'carries exactly two axles')
        for axle in bogie.axles:
            if axle not in v.axle_names:
                raise ParameterError(f'bogie.{name}.axles: {axle!r} is not one of '
                                     f'vehicle.axles = {list(v.axle_names)}')
            if axle in carried:
                raise ParameterError(f'bogie.{name}.axles: axle {axle!r} is already on bogie '
                                     f'{carried[axle]!r}')
            carried[axle] = name
        front, rear = (v.axle[a].x_m for a in bogie.axles)
        if not rear < bogie.pivot_x_m < front:
            raise ParameterError(
                f'bogie.{name}.pivot_x_m = {bogie.pivot_x_m} m: the pivot must lie between its '
                f'axles ({rear} m and {front} m), front axle first')
    if len(v.axles) == 1 and v.bogies:
        raise ParameterError('vehicle.bogies: a one-axle vehicle has no bogie')


_SECTIONS = {'axle': AxleParameters, 'payload': PayloadParameters, 'bogie': BogieParameters}


def _coerce(cls, values: Mapping[str, Any], section: str):
    """Build one section's dataclass (the roll plane's rule); an error names the section."""
    if not isinstance(values, Mapping):
        raise ParameterError(f'{section}: expected a mapping, got {values!r}')
    try:
        return coerce_section(cls, values, section)
    except ParameterError as exc:
        if str(exc).startswith(f'{section}:'):
            raise
        raise ParameterError(f'{section}.{exc}') from None


def is_full_vehicle(body: Mapping[str, Any]) -> bool:
    """Return whether a parameters mapping (its `vehicle` section) describes a full vehicle."""
    vehicle = body.get('vehicle') or {}
    return isinstance(vehicle, Mapping) and 'axles' in vehicle


def full_vehicle_from_mapping(body: Mapping[str, Any]):
    """
    Build (FullVehicleParameters, ModelOptions) from a full-vehicle file's parameters.

    `body` is the ros__parameters mapping (or a plain one) with the `vehicle`, `axle`,
    `bogie`, `payload` and `model` sections.
    """
    vehicle = dict(body.get('vehicle') or {})
    lists = {key: names_list(f'vehicle.{key}', vehicle.pop(key, ()))
             for key in ('axles', 'bogies', 'payloads')}
    parts = {}
    for key, section in (('axles', 'axle'), ('bogies', 'bogie'), ('payloads', 'payload')):
        given = body.get(section) or {}
        if not isinstance(given, Mapping):
            raise ParameterError(f'{section}: expected a mapping, got {given!r}')
        for name in lists[key]:
            _check_name(key, name, lists[key])
            if name not in given:
                raise ParameterError(f'{section}.{name}: listed in vehicle.{key} but has no '
                                     'section of its own')
        extra = sorted(set(given) - set(lists[key]))
        if extra:
            raise ParameterError(f'{section}: {", ".join(extra)} not listed in vehicle.{key} = '
                                 f'{list(lists[key])}')
        parts[key] = tuple(_coerce(_SECTIONS[section], given.get(name) or {},
                                   f'{section}.{name}') for name in lists[key])
        if section == 'axle':
            for name, axle in zip(lists[key], parts[key]):
                for location, only in LOCATION_FIELDS.items():
                    stray = sorted(set(only) & set(given[name]))
                    if location != axle.lateral_location and stray:
                        raise ParameterError(
                            f'axle.{name}.{stray[0]}: only an axle with lateral_location '
                            f'{location} has it (this one: {axle.lateral_location})')
    body_parameters = _coerce(BodyParameters, vehicle, 'vehicle')
    model = body.get('model') or {}
    if not isinstance(model, Mapping):
        raise ParameterError(f'model: expected a mapping, got {model!r}')
    options = _coerce(ModelOptions, model, 'model')
    if options.dof != 5 or options.overturning_moment:
        raise ParameterError('model.dof and model.overturning_moment are options of the '
                             'roll-plane model; a full vehicle has its rods rigid and no '
                             'overturning moment (leave them unset)')
    return FullVehicleParameters(
        body=body_parameters, axle_names=lists['axles'], axles=parts['axles'],
        bogie_names=lists['bogies'], bogies=parts['bogies'], payload_names=lists['payloads'],
        payloads=parts['payloads']), options


def full_vehicle_from_flat(values: Mapping[str, Any]):
    """
    Build (FullVehicleParameters, ModelOptions) from flat node parameters.

    `vehicle.axles`, `vehicle.<field>`, `axle.<name>.<field>`, `bogie.<name>.<field>`,
    `payload.<name>.<field>`, `model.<field>`, as a node holds a full-vehicle file's values;
    other names are ignored.
    """
    nested = {'vehicle': {}, 'model': {}, 'axle': {}, 'bogie': {}, 'payload': {}}
    for name, value in values.items():
        section, _, rest = name.partition('.')
        if section in ('vehicle', 'model') and rest:
            nested[section][rest] = value
        elif section in ('axle', 'bogie', 'payload') and '.' in rest:
            item, _, key = rest.partition('.')
            nested[section].setdefault(item, {})[key] = value
    return full_vehicle_from_mapping(nested)


def vehicle_from_flat(values: Mapping[str, Any]):
    """
    Build (vehicle, ModelOptions) from flat node (or recorded) parameters, either kind.

    A full vehicle's (`vehicle.axles` among them: `full_vehicle_from_flat`), else a roll
    plane's (`parameters.from_flat`): every node, the session and the replay build theirs here.
    """
    return (full_vehicle_from_flat(values) if 'vehicle.axles' in values
            else from_flat(values))


def vehicle_from_mapping(values: Mapping[str, Any]):
    """Build (vehicle, ModelOptions) of a roll-plane or a full-vehicle file's mapping."""
    body = ros_parameters(values)
    return full_vehicle_from_mapping(body) if is_full_vehicle(body) else from_mapping(values)


def wheel_names_of(axle_names) -> Tuple[str, ...]:
    """Return the wheels' names of these axles, axle by axle, left then right."""
    return tuple(f'{a}_{side}' for a in axle_names for side in ('left', 'right'))


def load_vehicle_file(path):
    """Load (vehicle, ModelOptions) from a roll-plane or a full-vehicle file; errors name it."""
    return load_file(path, vehicle_from_mapping)


LIST_FIELDS = {'axles': 'axle', 'bogies': 'bogie', 'payloads': 'payload'}


def section_specs() -> list:
    """Return every full-vehicle ParameterSpec once, a section's named `axle.<name>.*` (docs)."""
    return [*flat_specs({}), *(_fixed(section, spec) for section in LIST_FIELDS.values()
                               for spec in schema_specs(_SECTIONS[section], f'{section}.<name>'))]


def _fixed(section: str, spec: ParameterSpec) -> ParameterSpec:
    """Return a section's spec as a node declares it: what shapes the model is read-only."""
    field_name = spec.name.rsplit('.', 1)[1]
    if section == 'axle' and field_name == 'lateral_location':
        return replace(spec, read_only=True)
    if section == 'bogie' and field_name == 'axles':
        return replace(spec, read_only=True, names=True)
    return spec


def flat_specs(values: Mapping[str, Any]) -> list:
    """
    Return the ParameterSpecs of a full vehicle's flat parameters, for the parts `values` list.

    `values` holds at least `vehicle.axles` (and `vehicle.bogies`, `vehicle.payloads` if any,
    each axle's `lateral_location` if not the default), as a node's overrides do: the names
    decide which parameters there are, so they and the locations are read-only. An axle has
    the fields of its lateral location only; `model.kind` is the one model option.
    """
    specs = [ParameterSpec(f'vehicle.{key}', (), f'the {section}s, each with its section '
                           f'{section}.<name>.*' + (', front to back' if key == 'axles' else ''),
                           read_only=True, names=True)
             for key, section in LIST_FIELDS.items()]
    specs += schema_specs(BodyParameters, 'vehicle')
    lists = {key: names_list(f'vehicle.{key}', values.get(f'vehicle.{key}'))
             for key in LIST_FIELDS}
    for key, section in LIST_FIELDS.items():
        for name in lists[key]:
            _check_name(key, name, lists[key])
            prefix = f'{section}.{name}'
            location = values.get(f'{prefix}.lateral_location', AxleParameters.lateral_location)
            for spec in schema_specs(_SECTIONS[section], prefix):
                field_name = spec.name[len(prefix) + 1:]
                if section != 'axle' or not any(field_name in only and kind != location
                                                for kind, only in LOCATION_FIELDS.items()):
                    specs.append(_fixed(section, spec))
    kind = next(s for s in schema_specs(ModelOptions, 'model') if s.name == 'model.kind')
    return specs + [replace(kind, read_only=True)]


def flat_parameters(section: Mapping[str, Any], prefix: str = '') -> dict:
    """Return a parameters file's nested mapping as a node holds it: {'axle.front.x_m': ...}."""
    flat = {}
    for key, value in section.items():
        if isinstance(value, Mapping):
            flat.update(flat_parameters(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def ros_parameters(values: Mapping[str, Any]) -> Mapping[str, Any]:
    """Return the parameters of a ROS 2 parameters file's first node (or the mapping itself)."""
    if not isinstance(values, Mapping):
        raise ParameterError(f'parameters: expected a mapping, got {type(values).__name__}')
    for node_section in values.values():
        if isinstance(node_section, Mapping) and 'ros__parameters' in node_section:
            return node_section['ros__parameters']
    return values


def load_full_vehicle(path):
    """Load (FullVehicleParameters, ModelOptions) from a full-vehicle file; errors name it."""
    return load_file(path, lambda values: full_vehicle_from_mapping(ros_parameters(values)))
