"""
Vehicle and model parameters: one typed structure, its YAML schema and its validation.

The defaults are the candidate highway bus of Yin (1997), Tables 2.1 and 2.2, lumped into the roll
plane. Every field carries its unit, meaning, source and allowed range; `schema()` lists them so
the README, the ROS parameter descriptors and the validation all come from the same table.

Axes are REP 103 (y left, z up, roll about +x positive lifting the left side), units SI.
"""

from dataclasses import dataclass, field, fields, replace
import math
from pathlib import Path
from typing import Any, Mapping

import yaml

from . import tables

THESIS = 'Yin 1997'
STANDARD_GRAVITY_M_PER_S2 = 9.80665   # ISO 80000-3; a vehicle's own g is gravity_m_per_s2


class ParameterError(ValueError):
    """A parameter value of the wrong type, out of range, or geometrically impossible."""


class TablePairIncomplete(ParameterError):
    """A force table whose two lists differ in length: one set without the other (yet)."""


def setting(default, unit, description, source, low=None, high=None, low_open=False, choices=None):
    """Make a dataclass field with the metadata that `schema` lists and `validate` checks."""
    meta = {
        'unit': unit,
        'description': description,
        'source': source,
        'low': low,
        'high': high,
        'low_open': low_open,
        'choices': choices,
    }
    return field(default=default, metadata=meta)


_POS = {'low': 0.0, 'low_open': True}
_NONNEG = {'low': 0.0}
_TABLE_USE = ('nonlinear model; linear between points, extended along the end segments; empty: '
              'the linear element')


def table_setting(unit, description, source='user'):
    """Make a field holding one list of a force table (empty by default)."""
    return setting((), unit, f'{description} ({_TABLE_USE})', source)


class PanhardRodGeometry:
    """A rod's length and side from its fields: the roll plane's and every full-vehicle axle's."""

    @property
    def rod_length_m(self) -> float:
        """Panhard rod length L = e + c."""
        return self.rod_axle_half_track_m + self.rod_body_half_track_m

    @property
    def axle_end_sign(self) -> float:
        """Lateral sign (REP 103 y) of the rod's axle-end joint E: -1 on the right."""
        return -1.0 if self.rod_axle_end_side == 'right' else 1.0


@dataclass(frozen=True)
class VehicleParameters(PanhardRodGeometry):
    """Roll-plane parameters of a beam-axle vehicle located by a Panhard rod (SI units)."""

    sprung_mass_kg: float = setting(14111.0, 'kg', 'sprung mass', f'{THESIS}, Table 2.2', **_POS)
    unsprung_mass_kg: float = setting(
        3616.0, 'kg', 'composite (front, drive, tag) axle mass', f'{THESIS}, Table 2.2', **_POS
    )
    sprung_roll_inertia_kg_m2: float = setting(
        19300.0, 'kg m^2', 'sprung roll inertia about its cg', f'{THESIS}, Table 2.2', **_POS
    )
    unsprung_roll_inertia_kg_m2: float = setting(
        3814.0, 'kg m^2', 'axle roll inertia about its cg', f'{THESIS}, Table 2.2', **_POS
    )
    spring_rate_n_per_m: float = setting(
        480e3, 'N/m', 'suspension spring rate, each side', f'{THESIS}, Table 2.2', **_POS
    )
    damping_n_s_per_m: float = setting(
        32.92e3,
        'N s/m',
        'suspension damping, each side (4 x 8230)',
        f'{THESIS}, Table 2.1',
        **_NONNEG,
    )
    tyre_vertical_stiffness_n_per_m: float = setting(
        3755e3,
        'N/m',
        'tyre vertical stiffness, each side (4 x 938.7 kN/m)',
        f'{THESIS}, Table 2.2',
        **_POS,
    )
    tyre_vertical_damping_n_s_per_m: float = setting(
        0.0,
        'N s/m',
        'tyre vertical damping, each side',
        'estimated: not legible in the thesis, taken as 0',
        **_NONNEG,
    )
    tyre_lateral_stiffness_n_per_m: float = setting(
        3504e3,
        'N/m',
        'tyre lateral stiffness, each side (4 x 875.9 kN/m)',
        f'{THESIS}, Table 2.2',
        **_POS,
    )
    tyre_lateral_damping_n_s_per_m: float = setting(
        0.0,
        'N s/m',
        'tyre lateral damping, each side',
        'estimated: not legible in the thesis, taken as 0',
        **_NONNEG,
    )
    tyre_friction_coefficient: float = setting(
        1.0,
        '-',
        "road-tyre friction coefficient: a tyre's lateral force is at most this times its "
        'elastic load (k_t times its compression), beyond it the tyre slides sideways '
        "(nonlinear model; 0: no limit, the tyres grip as the thesis's do)",
        'assumed: a dry road, 0.8-1.0 for truck tyres; the thesis has no limit. At 1.0 no '
        "shipped vehicle's outer tyre slides before its inner wheel lifts (0.75-0.88 g)",
        low=0.0, high=5.0,
    )
    bump_stop_clearance_m: float = setting(
        0.05, 'm', 'spring compression beyond its static length at which the bump stop '
        'engages (nonlinear model)', 'assumed: a typical jounce clearance', **_POS
    )
    bump_stop_stiffness_n_per_m: float = setting(
        0.0, 'N/m', 'bump stop stiffness, each side, added to the spring beyond its clearance '
        '(nonlinear model; 0: no stop)', 'user', **_NONNEG
    )
    rebound_stop_clearance_m: float = setting(
        0.05, 'm', 'spring extension beyond its static length at which the rebound stop '
        'engages (nonlinear model)', 'assumed: a typical rebound clearance', **_POS
    )
    rebound_stop_stiffness_n_per_m: float = setting(
        0.0, 'N/m', 'rebound stop stiffness, each side, pulling the spring back beyond its '
        'clearance (nonlinear model; 0: no stop)', 'user', **_NONNEG
    )
    spring_table_compression_m: tuple = table_setting(
        'm', "spring table: each spring's compression from its static length (+ bump), its "
        'points')
    spring_table_force_n: tuple = table_setting(
        'N', "spring table: the force beyond the spring's static load there (+ compression), "
        'through (0, 0), rising; replaces spring_rate_n_per_m in the nonlinear model')
    damper_table_velocity_m_per_s: tuple = table_setting(
        'm/s', "damper table: the damper's compression velocity (+ bump, - rebound), its points")
    damper_table_force_n: tuple = table_setting(
        'N', 'damper table: its force there (+ resisting compression), through (0, 0), never '
        'falling; replaces damping_n_s_per_m in the nonlinear model')
    bump_stop_table_penetration_m: tuple = table_setting(
        'm', 'bump stop table: compression beyond bump_stop_clearance_m, from 0')
    bump_stop_table_force_n: tuple = table_setting(
        'N', 'bump stop table: its force there, from 0, never falling; instead of '
        'bump_stop_stiffness_n_per_m')
    rebound_stop_table_penetration_m: tuple = table_setting(
        'm', 'rebound stop table: extension beyond rebound_stop_clearance_m, from 0')
    rebound_stop_table_force_n: tuple = table_setting(
        'N', 'rebound stop table: its pull there, from 0, never falling; instead of '
        'rebound_stop_stiffness_n_per_m')
    half_spring_track_m: float = setting(
        0.7, 'm', 'half spring track a_s', f'{THESIS}, Table 2.2', **_POS
    )
    half_damper_track_m: float = setting(
        0.75,
        'm',
        'half damper track a_d',
        'estimated: not legible; 0.75 m reproduces the reported response peaks',
        **_POS,
    )
    half_tyre_track_m: float = setting(
        1.03, 'm', 'half tyre track b', f'{THESIS}, Table 2.2', **_POS)
    unsprung_cg_height_m: float = setting(
        0.5, 'm', 'axle cg height above ground R_0', f'{THESIS}, Table 2.2', **_POS
    )
    sprung_cg_above_rod_m: float = setting(
        0.62, 'm', "sprung cg above the rod's body-end joint S: H (the rod's centre only when "
        'level)', f'{THESIS}, Table 2.2', **_POS
    )
    rod_above_unsprung_cg_m: float = setting(
        0.1, 'm', "rod's axle-end joint E above the axle cg: h (= d_2; the rod's centre only "
        'when level)', f'{THESIS}, Table 2.2'
    )
    rod_axle_half_track_m: float = setting(
        0.4,
        'm',
        'lateral distance of the rod axle-end joint E from the axle cg e',
        f'{THESIS}, Table 2.2',
        **_POS,
    )
    rod_body_half_track_m: float = setting(
        0.4,
        'm',
        "lateral distance of the rod body-end joint S from the sprung cg's axis c",
        f'{THESIS}, Table 2.2',
        **_POS,
    )
    rod_installation_angle_rad: float = setting(
        0.0,
        'rad',
        'angle of the rod (length e + c along it) from horizontal: S lies (e + c) sin a above E '
        "and the axle s (e + c)(1 - cos a) off the body's axis, on S's side",
        f'{THESIS}, ch. 2 (0 nominal, -3..+3 deg studied)',
        low=-math.radians(30),
        high=math.radians(30),
    )
    rod_axle_end_side: str = setting(
        'right',
        '',
        'side (REP 103) of the rod axle-end joint E; "left" mirrors the vehicle',
        f'{THESIS}, Fig. 2.3 (E at -X, i.e. on the right)',
        choices=('right', 'left'),
    )
    sprung_cg_above_base_m: float = setting(
        0.2,
        'm',
        'sprung cg above the spring-top plane h_s (kinetostatic model only)',
        f'{THESIS}, ch. 2, checked against section 2.4',
        **_NONNEG,
    )
    sprung_cg_lateral_offset_m: float = setting(
        0.0,
        'm',
        'lateral offset of the sprung cg (asymmetric payload), + to the left',
        'seeds 001/002 (e.g. 5.19 mm); 0 for the thesis bus',
        low=-0.5,
        high=0.5,
    )
    rod_mass_kg: float = setting(
        8.0,
        'kg',
        'Panhard rod mass (9-DOF only)',
        'estimated: steel bar 0.8 m x 40 mm (thesis: < 0.06 % of sprung mass)',
        **_POS,
    )
    rod_roll_inertia_kg_m2: float = setting(
        0.4267,
        'kg m^2',
        'Panhard rod roll inertia about its centre (9-DOF only)',
        'estimated: m L^2 / 12 of the rod above',
        **_POS,
    )
    bushing_stiffness_n_per_m: float = setting(
        5.0e8,
        'N/m',
        'radial stiffness of each rod bushing (9-DOF only)',
        'estimated: thesis says "extremely stiff"; 500 kN/mm puts the 9-DOF lateral mode within '
        '1 % of the 5-DOF (thesis: the models agree within 1.32 %)',
        **_POS,
    )
    bushing_damping_n_s_per_m: float = setting(
        5.0e3,
        'N s/m',
        'radial damping of each rod bushing (9-DOF only)',
        'estimated: not legible; rubber bushing, loss factor about 0.1 at 100 Hz',
        **_NONNEG,
    )
    gravity_m_per_s2: float = setting(
        9.81, 'm/s^2', 'gravitational acceleration', f'{THESIS}', **_POS)

    def __post_init__(self):
        for f in fields(self):
            if f.default == ():
                object.__setattr__(self, f.name, _numbers(f.name, getattr(self, f.name)))
        validate(self)

    @property
    def spring_table(self) -> tables.Table:
        """Return the spring table (compression from the static length, force beyond it)."""
        return self._table('spring_table_compression_m', 'spring_table_force_n', tables.SPRING)

    @property
    def damper_table(self) -> tables.Table:
        """Return the damper table (compression velocity, force)."""
        return self._table('damper_table_velocity_m_per_s', 'damper_table_force_n',
                           tables.DAMPER)

    @property
    def bump_stop_table(self) -> tables.Table:
        """Return the bump stop table (penetration beyond its clearance, force)."""
        return self._table('bump_stop_table_penetration_m', 'bump_stop_table_force_n',
                           tables.STOP)

    @property
    def rebound_stop_table(self) -> tables.Table:
        """Return the rebound stop table (penetration beyond its clearance, pull)."""
        return self._table('rebound_stop_table_penetration_m', 'rebound_stop_table_force_n',
                           tables.STOP)

    def _table(self, x_name, f_name, rule) -> tables.Table:
        try:
            return tables.check(x_name, getattr(self, x_name), f_name, getattr(self, f_name),
                                rule)
        except tables.TableLengthError as exc:
            raise TablePairIncomplete(str(exc)) from None
        except tables.TableError as exc:
            raise ParameterError(str(exc)) from None

    @property
    def sprung_cg_height_m(self) -> float:
        """Return the static sprung cg height above the road, R_0 + h + H."""
        return (
            self.unsprung_cg_height_m + self.rod_above_unsprung_cg_m + self.sprung_cg_above_rod_m
        )

    def mirrored(self) -> 'VehicleParameters':
        """Return the vehicle reflected in its centre plane (rod side swapped, offset negated)."""
        side = 'left' if self.rod_axle_end_side == 'right' else 'right'
        return replace(
            self,
            rod_axle_end_side=side,
            sprung_cg_lateral_offset_m=-self.sprung_cg_lateral_offset_m,
        )

    def with_values(self, **changes) -> 'VehicleParameters':
        """Return a validated copy with some values changed."""
        return replace(self, **changes)


@dataclass(frozen=True)
class ModelOptions:
    """Choices of model that are not properties of the vehicle."""

    kind: str = setting(
        'linear',
        '',
        'linear: the thesis models (section 3.2), small motion; nonlinear: the 5-DOF rigid-rod '
        'model at any angle with tyres that leave the road (model.dof must be 5; the '
        'overturning moment is inherent)',
        'linear: Yin 1997; nonlinear: its chapter 2 geometry',
        choices=('linear', 'nonlinear'),
    )
    dof: int = setting(
        5,
        '',
        'roll-plane model: 5 (rigid massless rod) or 9 (rod mass, bushings)',
        f'{THESIS}, section 3.2',
        choices=(5, 9),
    )
    overturning_moment: bool = setting(
        False,
        '',
        'include -m_s g H of the sprung mass rolling about a roll centre below its cg',
        'off reproduces the thesis frequencies (spec note a); on is physically complete',
        choices=(False, True),
    )

    def __post_init__(self):
        validate(self)
        if self.kind == 'nonlinear' and self.dof != 5:
            raise ParameterError(f'model.dof = {self.dof}: model.kind nonlinear is the 5-DOF '
                                 'rigid-rod model; set model.dof to 5')


def schema(cls=VehicleParameters):
    """List the fields of a parameter structure with unit, source, range and choices."""
    return [
        {
            'name': f.name,
            'default': f.default,
            'type': f.type if isinstance(f.type, str) else f.type.__name__,
            **f.metadata,
        }
        for f in fields(cls)
    ]


@dataclass(frozen=True)
class ParameterSpec:
    """
    One parameter as a node declares it, validates it and the docs list it.

    The vehicle, model and scenario specs come from their dataclasses' `schema`; the nodes' own
    settings are written as specs. `low`/`high` bound numbers (`low_open`: strictly above low),
    `choices` lists the allowed values; the unit is SI unless `unit` says otherwise; `names`
    makes a tuple default a list of names (a full vehicle's `vehicle.axles`), not of numbers.
    """

    name: str
    default: Any
    description: str
    unit: str = ''
    low: Any = None
    high: Any = None
    low_open: bool = False
    choices: Any = None
    read_only: bool = False
    source: str = ''
    names: bool = False

    @classmethod
    def from_row(cls, name, row, read_only=False) -> 'ParameterSpec':
        """Make the spec of a `schema` row under the ROS name `name`."""
        return cls(name, row['default'], row['description'], row['unit'], row['low'],
                   row['high'], row['low_open'], row['choices'], read_only, row['source'])

    @property
    def kind(self) -> type:
        """Return the value's type: bool, int, float, str or tuple (a list of numbers)."""
        return type(self.default)

    def allowed(self) -> str:
        """Return the range or the choices as text: '(0 .. 10]', '>= 0', 'foh, zoh', 'any'."""
        if self.choices is not None:
            return ', '.join(str(c) for c in self.choices)
        if self.kind is tuple:
            return 'list of names' if self.names else 'list of numbers'
        if self.low is None and self.high is None:
            return 'any'
        if self.high is None:
            return f'{">" if self.low_open else ">="} {self.low:g}'
        if self.low is None:
            return f'<= {self.high:g}'
        return f'{"(" if self.low_open else "["}{self.low:g} .. {self.high:g}]'

    def shown_default(self) -> str:
        """Return the default as the docs show it."""
        if isinstance(self.default, float):
            return f'{self.default:g}'
        if isinstance(self.default, tuple):
            return '[' + ', '.join(str(v) if self.names else f'{v:g}'
                                   for v in self.default) + ']'
        return str(self.default) if self.default != '' else '(empty)'

    def check(self, value) -> None:
        """Raise ParameterError naming the parameter if `value` is not allowed."""
        if self.choices is not None:
            if value not in self.choices or type(value) is not type(self.choices[0]):
                raise ParameterError(f'{self.name} = {value!r}: must be one of '
                                     f'{", ".join(map(repr, self.choices))}')
        elif isinstance(self.default, str):
            if not isinstance(value, str):
                raise ParameterError(f'{self.name} = {value!r}: expected a string')
        elif isinstance(self.default, bool):
            if not isinstance(value, bool):
                raise ParameterError(f'{self.name} = {value!r}: expected true or false')
        elif self.names:
            names_list(self.name, value)
        elif isinstance(self.default, tuple):
            for v in _numbers(self.name, value):
                _check_number(self.name, v, {'low': None, 'high': None, 'low_open': False,
                                             'unit': self.unit})
        else:
            if isinstance(self.default, int) and not isinstance(value, int):
                raise ParameterError(f'{self.name} = {value!r}: expected an integer')
            _check_number(self.name, value, {'low': self.low, 'high': self.high,
                                             'low_open': self.low_open, 'unit': self.unit})


def schema_specs(cls, prefix, read_only=False):
    """Return the specs of a parameter dataclass's fields, named `prefix.field`."""
    return [ParameterSpec.from_row(f'{prefix}.{row["name"]}', row, read_only)
            for row in schema(cls)]


def checked_values(specs, values) -> dict:
    """
    Return the values of `specs` from node parameters `values` (name -> value), checked.

    Each is the given value or the spec's default, of the spec's type, keyed by its name
    without the section prefix (`imu.rate_hz` -> `rate_hz`); ParameterError names a bad one.
    """
    checked = {}
    for spec in specs:
        value = values.get(spec.name, spec.default)
        spec.check(value)
        checked[spec.name.split('.', 1)[1]] = spec.kind(value)
    return checked


def names_list(name, value) -> tuple:
    """Return a list-of-names parameter as a tuple of str (None, a ROS unset list: empty)."""
    if value is None:
        return ()
    if isinstance(value, str) or not hasattr(value, '__iter__') or not all(
            isinstance(v, str) for v in value):
        raise ParameterError(f'{name} = {value!r}: expected a list of names')
    return tuple(value)


def _numbers(name, value) -> tuple:
    """Return a list parameter as a tuple of floats (None, a ROS unset list: empty)."""
    if value is None:
        return ()
    if isinstance(value, (str, bytes)) or not hasattr(value, '__iter__'):
        raise ParameterError(f'{name} = {value!r}: expected a list of numbers')
    values = tuple(value)
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ParameterError(f'{name} = {list(values)!r}: expected a list of numbers, '
                                 f'{v!r} is not one')
    return tuple(float(v) for v in values)


def _check_number(name, value, meta):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{name} = {value!r}: expected a number')
    if not math.isfinite(value):
        raise ParameterError(f'{name} = {value!r}: must be finite')
    low, high = meta['low'], meta['high']
    if low is not None and (value < low or (meta['low_open'] and value == low)):
        bound = f'> {low}' if meta['low_open'] else f'>= {low}'
        raise ParameterError(f'{name} = {value!r} {meta["unit"]}: must be {bound}')
    if high is not None and value > high:
        raise ParameterError(f'{name} = {value!r} {meta["unit"]}: must be <= {high}')


def validate(params):
    """Check every field and the geometry; raise ParameterError naming the parameter."""
    for f in fields(params):
        ParameterSpec.from_row(f.name, {'default': f.default, **f.metadata}).check(
            getattr(params, f.name))
    if isinstance(params, VehicleParameters):
        _validate_geometry(params)
        _validate_tables(params)


def _validate_tables(p: 'VehicleParameters'):
    """Check each table (the properties raise ParameterError) and a stop's one definition."""
    p.spring_table, p.damper_table
    for kind in ('bump', 'rebound'):
        table = getattr(p, f'{kind}_stop_table')
        stiffness = getattr(p, f'{kind}_stop_stiffness_n_per_m')
        if stiffness > 0.0 and table:
            raise ParameterError(
                f'{kind}_stop_stiffness_n_per_m = {stiffness} and {kind}_stop_table_force_n = '
                f'{list(getattr(p, f"{kind}_stop_table_force_n"))}: give a stop a stiffness or '
                'a table, not both')


def _validate_geometry(p: VehicleParameters):
    if p.unsprung_cg_height_m + p.rod_above_unsprung_cg_m <= 0.0:
        raise ParameterError(
            f'rod_above_unsprung_cg_m = {p.rod_above_unsprung_cg_m} m puts the rod below the road'
        )
    spring_length = (
        p.rod_above_unsprung_cg_m
        + p.rod_length_m * math.sin(p.rod_installation_angle_rad)
        + p.sprung_cg_above_rod_m
        - p.sprung_cg_above_base_m
    )
    if spring_length <= 0.0:
        raise ParameterError(
            f'spring length at rest = {spring_length:.4g} m = rod_above_unsprung_cg_m '
            f'({p.rod_above_unsprung_cg_m}) + rod rise L sin(rod_installation_angle_rad) '
            f'({p.rod_length_m * math.sin(p.rod_installation_angle_rad):.4g}) + '
            f'sprung_cg_above_rod_m ({p.sprung_cg_above_rod_m}) - sprung_cg_above_base_m '
            f'({p.sprung_cg_above_base_m}): the spring tops must lie above the axle'
        )
    if p.sprung_cg_above_base_m > p.sprung_cg_above_rod_m:
        raise ParameterError(
            f'sprung_cg_above_base_m = {p.sprung_cg_above_base_m} m exceeds '
            f'sprung_cg_above_rod_m = {p.sprung_cg_above_rod_m} m: the spring tops would lie '
            'below the rod joint S'
        )
    if abs(p.sprung_cg_lateral_offset_m) >= p.half_spring_track_m:
        raise ParameterError(
            f'sprung_cg_lateral_offset_m = {p.sprung_cg_lateral_offset_m} m lies outside the '
            'springs '
            f'(half_spring_track_m = {p.half_spring_track_m} m)'
        )


def _coerce(cls, values: Mapping[str, Any], section: str):
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ParameterError(
            f'{section}: unknown parameter(s) {", ".join(unknown)}; ' f'known: {", ".join(known)}'
        )
    out = {}
    for name, value in values.items():
        default = known[name].default
        if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        out[name] = value
    return cls(**out)


def from_mapping(values: Mapping[str, Any]):
    """
    Build (VehicleParameters, ModelOptions) from a mapping with `vehicle` and `model` keys.

    Accepts the flat mapping itself, or a ROS 2 parameters file (`<node>: {ros__parameters:
    {...}}`), so the library and the node read the same file.
    """
    if not isinstance(values, Mapping):
        raise ParameterError(f'parameters: expected a mapping, got {type(values).__name__}')
    body = values
    for node_section in values.values():
        if isinstance(node_section, Mapping) and 'ros__parameters' in node_section:
            body = node_section['ros__parameters']
            break
    vehicle = body.get('vehicle', {}) or {}
    model = body.get('model', {}) or {}
    for section, mapping in (('vehicle', vehicle), ('model', model)):
        if not isinstance(mapping, Mapping):
            raise ParameterError(f'{section}: expected a mapping, got {mapping!r}')
    if 'axles' in vehicle:
        raise ParameterError(
            f'vehicle.axles = {vehicle["axles"]!r}: these are the parameters of a full vehicle '
            '(physics.full_vehicle_parameters.load_full_vehicle), not of a roll plane; sim_node, '
            'the replay and the studies run roll planes only for now')
    return _coerce(VehicleParameters, vehicle, 'vehicle'), _coerce(ModelOptions, model, 'model')


def from_flat(values: Mapping[str, Any]):
    """
    Build (VehicleParameters, ModelOptions) from flat node parameters (`vehicle.x`, `model.y`).

    What a node's parameters or a recording's parameters record hold; other names are ignored.
    The one reading of them: sim_node, controller_node and the replay all build theirs here.
    """
    nested = {'vehicle': {}, 'model': {}}
    for name, value in values.items():
        section, _, key = name.partition('.')
        if section in nested and key:
            nested[section][key] = value
    return from_mapping(nested)


def load(path):
    """Load (VehicleParameters, ModelOptions) from YAML; missing values take the defaults."""
    return load_file(path, from_mapping)


def load_file(path, build):
    """Return `build(mapping)` of a YAML file; ParameterError names the file and the value."""
    path = Path(path)
    try:
        values = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(f'{path}: cannot read parameters: {exc}') from exc
    try:
        return build(values)
    except (ParameterError, TypeError) as exc:
        raise ParameterError(f'{path}: {exc}') from exc


HIGHWAY_BUS = VehicleParameters()
