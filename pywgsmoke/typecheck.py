"""Type checks driven by dataclass annotations, shared by the parameter classes and scene files.

A checker takes ``(name, value)`` and returns the value normalised (plain ``int``, ``float``,
``bool``, tuples), or raises ParameterError naming the value and the type it must have. bools
are not numbers here (``True`` is no stiffness), strings are not sequences of numbers, and
complex numbers are refused rather than losing their imaginary part.
"""

from __future__ import annotations

import numbers
import types
import typing

from .errors import ParameterError


def is_number(value) -> bool:
    """A real int or float (numpy's included); not a bool, a string or a complex."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_integer(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_bool(name, value) -> bool:
    numpy_bool = getattr(value, "dtype", None) is not None and value.dtype.kind == "b" \
        and getattr(value, "shape", None) == ()
    if not (isinstance(value, bool) or numpy_bool):
        raise ParameterError(f"{name}={value!r}: must be a boolean (true or false)")
    return bool(value)


def check_int(name, value) -> int:
    if not is_integer(value):
        raise ParameterError(f"{name}={value!r}: must be an integer")
    return int(value)


def check_float(name, value) -> float:
    if not is_number(value):
        raise ParameterError(f"{name}={value!r}: must be a number")
    return float(value)


def check_str(name, value) -> str:
    if not isinstance(value, str):
        raise ParameterError(f"{name}={value!r}: must be a string")
    return value


_BASIC = {bool: check_bool, int: check_int, float: check_float, str: check_str}


def _sequence(name, value, what: str) -> tuple:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ParameterError(f"{name}={value!r}: must be {what}")
    return tuple(value)


def checker(hint, special: dict | None = None, owner: str = "a field"):
    """The check for an annotation: ``special`` (hint -> check) first, then bool, int, float,
    str, ``X | None``, fixed tuples ``tuple[X, Y, Z]`` and ``tuple[X, ...]``. TypeError for any
    other annotation, so a new field of a new type cannot go unchecked."""
    special = special or {}
    if hint in special:
        return special[hint]
    if hint in _BASIC:
        return _BASIC[hint]
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType) and len(args) == 2 and type(None) in args:
        inner = checker(next(a for a in args if a is not type(None)), special, owner)
        return lambda name, value: None if value is None else inner(name, value)
    if origin is tuple and args and args[-1] is not Ellipsis:
        items = [checker(a, special, owner) for a in args]
        what = f"{len(items)} values" if len({*args}) > 1 else \
            f"{len(items)} {'numbers' if args[0] in (int, float) else 'values'}"

        def fixed(name, value):
            seq = _sequence(name, value, what)
            if len(seq) != len(items):
                raise ParameterError(f"{name}={value!r}: must be {what}")
            return tuple(check(f"{name}[{i}]", v) for i, (check, v) in
                         enumerate(zip(items, seq)))
        return fixed
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        item = checker(args[0], special, owner)

        def variable(name, value):
            seq = _sequence(name, value, "a sequence")
            return tuple(item(f"{name}[{i}]", v) for i, v in enumerate(seq))
        return variable
    raise TypeError(f"{owner}: no type check for the annotation {hint!r}")


def field_checks(cls, special: dict | None = None) -> dict:
    """Field name -> check, for every field of the dataclass ``cls``."""
    import dataclasses

    hints = typing.get_type_hints(cls)
    return {f.name: checker(hints[f.name], special, f"{cls.__name__}.{f.name}")
            for f in dataclasses.fields(cls)}
