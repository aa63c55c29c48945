"""Parameters declared once.

Each field of a parameter class (SimParams, Emitter, RenderParams, Scene, OrbitCamera) is made
with :func:`param`, which records its :class:`Spec`: one-line doc, unit, allowed range or
choices, its scene-file key, its slider range on the app's panel, and what a change costs.
Validation, the scene file's help, dump and checks, the panel and the error messages are all
derived from these specs; a test fails when a field has none.

The classes derive from :class:`Params`: construction checks every field (its type from the
annotation, then its range or choices) and then the class's ``_check`` for rules that relate
fields; :meth:`Params.replace` is the one way to copy with changes.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import MISSING, dataclass

from .errors import ParameterError
from .typecheck import field_checks, is_number

#: Spec.change values: what changing a field costs a running Simulation or Renderer.
#: "live": the uniform block is written again; "pipeline": pipelines or passes are made again
#: in place (a pipeline constant, a count); "rebuild": buffers or textures it sizes are made
#: again (the Renderer: a new Renderer).
CHANGES = ("live", "pipeline", "rebuild")


@dataclass(frozen=True)
class Spec:
    """What one field is. ``low``/``high``: the allowed range (None: unbounded; a number
    must be finite either way), each bound closed unless ``low_open``/``high_open``; vectors
    are checked component by component. ``choices``: the allowed strings. ``key``: the scene
    file's "section.key" ("": the class's ``SECTION`` and the field's name; None: no key of
    its own, as the tables of spheres and emitters). ``panel``: the app's slider range (True
    for a switch or a choice; None: not on the panel). ``change``: one of CHANGES."""

    doc: str
    unit: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    key: str | None = ""
    panel: tuple[float, float] | bool | None = None
    change: str = "live"

    def __post_init__(self):
        if self.panel is True and not (self.unit == "switch" or self.choices):
            raise ValueError("panel=True is for a switch or a choice; give a slider a range")
        if self.change not in CHANGES:
            raise ValueError(f"change={self.change!r}: one of {', '.join(CHANGES)}")

    @property
    def range_text(self) -> str:
        """The allowed range as a message shows it, e.g. "[0, 1]" or "(0, inf)"."""
        lo = "-inf" if self.low is None else _number(self.low)
        hi = "inf" if self.high is None else _number(self.high)
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        return f"{left}{lo}, {hi}{right}"

    def check(self, name: str, value, given=None):
        """``value`` (already of its annotated type) within range and choices, or
        ParameterError naming ``name`` and the value as ``given`` (default ``value``)."""
        given = value if given is None else given
        if self.choices:
            if value not in self.choices:
                raise ParameterError(f"{name}={given!r}: allowed {', '.join(self.choices)}")
            return
        vector = isinstance(value, tuple)
        for i, item in enumerate(value if vector else (value,)):
            if not is_number(item):
                continue
            which = f"component {i} is {item!r}, " if vector else ""
            if not math.isfinite(item):
                raise ParameterError(f"{name}={given!r}: {which}must be finite")
            below = self.low is not None and (item <= self.low if self.low_open
                                              else item < self.low)
            above = self.high is not None and (item >= self.high if self.high_open
                                               else item > self.high)
            if below or above:
                raise ParameterError(f"{name}={given!r}: {which}allowed range {self.range_text}")

    def nearest(self, value):
        """The allowed value nearest ``value`` (of the field's type): clamped onto a closed
        bound of the range; None when there is none: not finite, at or past an open bound, or
        a string that is no choice. Vectors component by component."""
        if isinstance(value, tuple):
            items = tuple(self.nearest(item) for item in value)
            return None if None in items else items
        if isinstance(value, (bool, str)):
            return value if not self.choices or value in self.choices else None
        if not math.isfinite(value):
            return None
        kind = type(value)
        if self.low is not None:
            if self.low_open and value <= self.low:
                return None
            value = max(value, self.low)
        if self.high is not None:
            if self.high_open and value >= self.high:
                return None
            value = min(value, self.high)
        return kind(value)


def _number(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


def param(default=MISSING, *, default_factory=MISSING, doc: str, unit: str, **spec):
    """A dataclass field with its :class:`Spec` (keywords as Spec's)."""
    meta = {"spec": Spec(doc=doc, unit=unit, **spec)}
    if default_factory is not MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def specs(cls) -> dict[str, Spec]:
    """Field name -> Spec of a parameter class (or instance), in field order."""
    out = {}
    for f in dataclasses.fields(cls):
        spec = f.metadata.get("spec")
        if spec is None:
            owner = cls.__name__ if isinstance(cls, type) else type(cls).__name__
            raise TypeError(f"{owner}.{f.name} has no Spec: declare it with param()")
        out[f.name] = spec
    return out


def scene_keys(cls) -> dict[str, str]:
    """Field name -> scene-file key ("section.key") of the fields that have one."""
    section = getattr(cls, "SECTION", "")
    out = {}
    for name, spec in specs(cls).items():
        if spec.key is None:
            continue
        key = spec.key or (f"{section}.{name}" if section else "")
        if not key:
            raise TypeError(f"{cls.__name__}.{name}: no scene-file key and no SECTION")
        out[name] = key
    return out


class Params:
    """Base of the validated parameter dataclasses.

    ``CHECKS``: annotation -> check for the types typecheck does not know, and ``SECTION``:
    the scene-file section of the fields whose Spec names no key (class attributes).
    ``_check()``: the rules between fields, run after each field's own.
    """

    CHECKS: dict = {}
    SECTION: str = ""
    _field_checks: dict | None = None

    @classmethod
    def field_checks(cls) -> dict:
        """Field name -> the check of its annotated type (made once per class)."""
        if cls.__dict__.get("_field_checks") is None:
            cls._field_checks = field_checks(cls, cls.CHECKS)
        return cls._field_checks

    def __post_init__(self) -> None:
        cls = type(self)
        checks = cls.field_checks()
        for name, spec in specs(cls).items():
            try:
                given = getattr(self, name)
                value = checks[name](name, given)
                spec.check(name, value, given)
            except ParameterError as exc:
                text = str(exc)
                head = f"{name}={given!r}: "
                reason = text[len(head):] if text.startswith(head) else None
                raise ParameterError(text, owner=cls, field=name, reason=reason) from None
            object.__setattr__(self, name, value)
        self._check()

    def _check(self) -> None:
        """Rules between fields (raise :meth:`_bad`); none by default."""

    def _bad(self, field: str, reason: str) -> ParameterError:
        """The error of ``field``'s value: ``reason`` says what is wrong with it."""
        return ParameterError(f"{field}={getattr(self, field)!r}: {reason}", owner=type(self),
                              field=field, reason=reason)

    def replace(self, **changes):
        """A copy with some fields changed, validated again."""
        return dataclasses.replace(self, **changes)
