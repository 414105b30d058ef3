"""ParameterDescriptors for the nodes' parameters, from ranges or from the library's schemas."""

import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


def descriptor(name, description, bounds, read_only, kind):
    """
    Make a descriptor with the range (numbers) or the choices (strings) that `bounds` gives.

    `bounds` is (low, high[, step]) for numbers, a tuple of names for strings, or None.
    """
    d = ParameterDescriptor(name=name, description=description, read_only=read_only)
    if kind is float and bounds is not None:
        d.floating_point_range = [
            FloatingPointRange(from_value=float(bounds[0]), to_value=float(bounds[1]), step=0.0)
        ]
    elif kind is int and bounds is not None:
        step = bounds[2] if len(bounds) > 2 else 1
        d.integer_range = [
            IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]), step=step)
        ]
    elif kind is str and bounds is not None:
        d.additional_constraints = 'one of: ' + ', '.join(bounds)
    return d


def schema_descriptor(name, row, read_only):
    """Make the descriptor of a `model.parameters.schema` row: description, unit, range."""
    kind = type(row['default'])
    if kind is str:
        bounds = row['choices']
    elif kind is bool or (row['low'] is None and row['high'] is None):
        bounds = None
    else:
        bounds = (row['low'] if row['low'] is not None else -math.inf,
                  row['high'] if row['high'] is not None else math.inf)
        if kind is int:
            bounds = tuple(int(b) if math.isfinite(b) else (2**63 - 1 if b > 0 else -2**63)
                           for b in bounds)
    text = f'{row["description"]} [{row["unit"] or "-"}]; {row["source"]}'
    if row['low_open']:
        text += f'; must be > {row["low"]}'
    return descriptor(name, text, bounds, read_only, kind)
