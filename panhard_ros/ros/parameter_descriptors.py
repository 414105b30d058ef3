"""ROS declarations of the library's ParameterSpecs: descriptors, --help text, typo refusal."""

import difflib
import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from rclpy.parameter import Parameter

from ..physics.parameters import ParameterError

INT64_MIN, INT64_MAX = -2**63, 2**63 - 1


def descriptor(spec) -> ParameterDescriptor:
    """Make the descriptor of a ParameterSpec: description with unit and source, range, choices."""
    text = spec.description + (f' [{spec.unit}]' if spec.unit else '')
    if spec.source:
        text += f'; {spec.source}'
    if spec.low_open:
        text += f'; must be > {spec.low:g}'
    d = ParameterDescriptor(name=spec.name, description=text, read_only=spec.read_only)
    if spec.names:
        # A list of names (a full vehicle's axles): a string array, typed dynamically for the
        # reason below (an empty list is a byte array to rclpy).
        d.type = ParameterType.PARAMETER_STRING_ARRAY
        d.dynamic_typing = True
        d.additional_constraints = 'a list of names (string array)'
    elif spec.kind is tuple:
        # A list of numbers, empty by default. rclpy types an empty default a byte array and
        # would then refuse every list of numbers (ros2/rclpy#912), so the parameter is
        # dynamically typed, as joint_state_publisher's source_list is; the value is checked as
        # a list of numbers (integers taken as floats) when it is set.
        d.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        d.dynamic_typing = True
        d.additional_constraints = 'a list of numbers (double array; integers are taken)'
    if spec.choices is not None:
        d.additional_constraints = 'one of: ' + ', '.join(str(c) for c in spec.choices)
        if spec.kind is int:
            low, high = min(spec.choices), max(spec.choices)
            step = high - low if len(spec.choices) == 2 else 1
            d.integer_range = [IntegerRange(from_value=low, to_value=high, step=step)]
    elif spec.low is not None or spec.high is not None:
        if spec.kind is float:
            d.floating_point_range = [FloatingPointRange(
                from_value=-math.inf if spec.low is None else float(spec.low),
                to_value=math.inf if spec.high is None else float(spec.high), step=0.0)]
        elif spec.kind is int:
            d.integer_range = [IntegerRange(
                from_value=INT64_MIN if spec.low is None else int(spec.low),
                to_value=INT64_MAX if spec.high is None else int(spec.high), step=1)]
    return d


def declare(node, specs):
    """
    Declare every spec on `node` with its default and descriptor.

    An integer is taken for a double (and integers for a list of numbers), from the command
    line, a params file or a set at run time (`ros2 param set x 15000`): rclpy would refuse it
    ("expected '3' got '2'"). A list of numbers holds a double array, also when empty (rclpy
    types an empty list as bytes, which `ros2 param dump` writes as null and nothing loads back).
    """
    by_name = {spec.name: spec for spec in specs}
    overrides = node._parameter_overrides   # rclpy keeps the command line's and files' here
    for spec in specs:
        if spec.name in overrides:
            overrides[spec.name] = as_declared_type(spec, overrides[spec.name])
        default = list(spec.default) if spec.kind is tuple else spec.default
        node.declare_parameter(spec.name, default, descriptor(spec))
        if spec.kind is tuple:   # (lists of numbers and of names)
            value = node.get_parameter(spec.name)
            typed = as_declared_type(spec, value)
            if typed.type_ != value.type_:
                node.set_parameters([typed])
    node.add_pre_set_parameters_callback(
        lambda params: [as_declared_type(by_name.get(p.name), p) for p in params])


def as_declared_type(spec, parameter: Parameter) -> Parameter:
    """Return `parameter` as its spec's type where it is a number of another kind, else as is."""
    if spec is None:
        return parameter
    kind, value = parameter.type_, parameter.value
    if spec.names:
        if kind == Parameter.Type.NOT_SET or (kind == Parameter.Type.BYTE_ARRAY
                                              and not len(value)):
            return Parameter(parameter.name, Parameter.Type.STRING_ARRAY, [])
        return parameter
    if spec.kind is float and kind == Parameter.Type.INTEGER:
        return Parameter(parameter.name, Parameter.Type.DOUBLE, float(value))
    if spec.kind is tuple:
        if kind == Parameter.Type.NOT_SET:
            # rcl reads a params file's [] as no value, and `ros2 param dump` writes that null.
            return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY, [])
        if (kind in (Parameter.Type.INTEGER_ARRAY, Parameter.Type.DOUBLE_ARRAY)
                or (kind == Parameter.Type.BYTE_ARRAY and not len(value))):
            return Parameter(parameter.name, Parameter.Type.DOUBLE_ARRAY,
                             [float(v) for v in value])
    return parameter


def help_lines(specs):
    """Return one line per parameter: name, default and unit, range or choices, description."""
    lines = []
    for spec in specs:
        unit = f' {spec.unit}' if spec.unit else ''
        access = ', read-only' if spec.read_only else ''
        lines.append(f'  {spec.name:44s} {spec.shown_default()}{unit}, {spec.allowed()}'
                     f'{access}: {spec.description}')
    return lines


def refuse_undeclared(node):
    """
    Raise ParameterError if a -p override or params-file entry names no declared parameter.

    rclpy keeps such overrides without a word (a typo'd name runs the node on the default);
    call this once every parameter is declared.
    """
    declared = sorted(node._parameters)
    unknown = sorted(set(node._parameter_overrides) - set(declared))
    if not unknown:
        return
    parts = []
    for name in unknown:
        close = difflib.get_close_matches(name, declared, n=3, cutoff=0.6)
        parts.append(f'{name!r} (closest: {", ".join(close)})' if close else repr(name))
    raise ParameterError(
        f'{node.get_name()} has no parameter {"; ".join(parts)}: set by -p or a params file; '
        f'`{node.get_name()} --help` lists them')
