"""Scene files: TOML with sections for the simulation, emitter, wind, spheres, light,
materials, camera and render settings.

A file only names what differs from the built-in default scene. Every key is checked: an
unknown section or key is an error (a typo must not pass silently), and a bad value names its
TOML key, the value and the allowed range. ``pywgsmoke scene --dump`` prints the default as a
file to start from.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .errors import ParameterError, cause_of
from .sim.params import Emitter, SimParams
from .spec import scene_keys, specs

#: The keys of a [[spheres]] table (a sphere is no parameter class of its own): unit and
#: meaning.
SPHERE_KEYS = {
    "center": ("m", "sphere centre, world space"),
    "radius": ("m", "sphere radius"),
    "path": ("s, m", "[[time, x, y, z], ...]: keyframes of a moving sphere"),
}

#: The sections of a scene file in the order a dump writes them; the fields' Specs say which
#: key of which section sets them.
SECTIONS = ("simulation", "emitter", "wind", "turbulence", "light", "materials", "camera",
            "render")


#: Keys a scene file may still hold from earlier versions, and what took their place.
_RETIRED = {
    "simulation.open_top": 'no key now: simulation.walls names the box\'s walls ("open-top": '
                           'open_top = true, "box": open_top = false; the default "floor-back" '
                           "is open air with a floor and a back wall)",
}


def _classes() -> dict[str, type]:
    from .render.camera import OrbitCamera
    from .render.params import RenderParams
    from .render.scene import Scene

    return {"sim": SimParams, "scene": Scene, "camera": OrbitCamera, "render": RenderParams}


def _section_map() -> dict[str, dict[str, tuple[str, str]]]:
    """Section -> TOML key -> (target, field name), from the fields' Specs."""
    sections: dict[str, dict[str, tuple[str, str]]] = {name: {} for name in SECTIONS}
    for target, cls in _classes().items():
        for name, key in scene_keys(cls).items():
            section, leaf = key.split(".")
            sections[section][leaf] = (target, name)
    return sections


@functools.cache
def help_table() -> dict[str, tuple[str, str]]:
    """Every key's (unit, meaning), for --dump and the messages (also ``HELP``)."""
    out = {}
    for cls in (*_classes().values(), Emitter):
        spec_of = specs(cls)
        for name, key in scene_keys(cls).items():
            out[key] = (spec_of[name].unit, spec_of[name].doc)
    for key, entry in SPHERE_KEYS.items():
        out[f"spheres.{key}"] = entry
    return out


def __getattr__(name: str):
    # HELP is made from the parameter classes on first use: importing this module does not
    # import the renderer.
    if name == "HELP":
        return help_table()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def note(key: str) -> str:
    """'[unit] meaning' of a TOML key such as "camera.yaw" (KeyError when unknown)."""
    unit, meaning = help_table()[key]
    return f"[{unit}] {meaning}"


@dataclass
class SceneConfig:
    """Everything a scene file sets: the simulation (and with it the box and spheres), the
    scene's light and colours, the camera and the render settings."""

    sim: SimParams
    scene: object
    camera: object
    render: object
    source: str = "<default>"


class SceneError(ParameterError):
    """A scene file problem; the message starts with the file and the TOML key."""


def _type_checks() -> dict[str, dict]:
    """Target -> field -> the check of its annotation (pywgsmoke.typecheck)."""
    checks = {target: dict(cls.field_checks()) for target, cls in _classes().items()}
    # [[emitters]] tables are made into Emitters (checked there) before these checks run.
    checks["sim"]["emitters"] = lambda name, value: value
    return checks


def _build(values: dict[str, dict], source: str) -> SceneConfig:
    try:
        made = {target: cls(**{name: value for name, (_key, value) in values[target].items()})
                for target, cls in _classes().items()}
    except ParameterError as exc:
        raise SceneError(f"{source}: {_keyed(exc, values)}") from None
    return SceneConfig(made["sim"], made["scene"], made["camera"], made["render"], source)


def _keyed(exc: ParameterError, written: dict[str, dict]) -> str:
    """A parameter's error in the scene file's words (:func:`_worded`); ``written``: target ->
    field -> (key, value as the file has it)."""
    target = next((t for t, cls in _classes().items() if cls is exc.owner), None)
    key = scene_keys(exc.owner).get(exc.field) if target else None
    if key is None:
        return _clean(exc)
    given = written[target].get(exc.field)
    return _worded(key, exc, given[1] if given else _default_of(exc.owner, exc.field))


def _worded(key: str, exc: ParameterError, value) -> str:
    """"key = value: what is wrong [unit]" of a parameter's error, the value as the file has
    it; "key: message [unit]" where the error gives no reason apart from the value."""
    unit = specs(exc.owner)[exc.field].unit
    if exc.reason is not None:
        return f"{key} = {value!r}: {exc.reason} [{unit}]"
    return f"{key}: {_clean(exc)} [{unit}]"


def _default_of(cls, name: str):
    """A field's default value."""
    field = next(f for f in dataclasses.fields(cls) if f.name == name)
    return field.default_factory() if field.default is dataclasses.MISSING else field.default


def _clean(exc: Exception) -> str:
    return str(exc).strip().splitlines()[0]


def _spheres(items, source: str) -> tuple[tuple, tuple]:
    """(spheres, their paths) of [[spheres]] tables (center, radius, and a path for one that
    moves)."""
    if not isinstance(items, list):
        raise SceneError(f"{source}: spheres: use [[spheres]] tables with center and radius")
    out, paths = [], []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise SceneError(f"{source}: spheres[{i}]: must be a table with center and radius")
        unknown = set(item) - {"center", "radius", "path"}
        if unknown:
            raise SceneError(f"{source}: spheres[{i}].{sorted(unknown)[0]}: unknown key "
                             "(known: center, radius, path)")
        if "center" not in item or "radius" not in item:
            raise SceneError(f"{source}: spheres[{i}]: needs both center and radius")
        out.append((item["center"], item["radius"]))
        paths.append(_from_toml(item.get("path", [])))
    while paths and not paths[-1]:
        paths.pop()
    return tuple(out), tuple(paths)


#: The keys of an [[emitters]] table: Emitter's fields, with the same names.
EMITTER_KEYS = tuple(key.split(".")[1] for key in scene_keys(Emitter).values())


def _emitters(items, source: str) -> tuple:
    if not isinstance(items, list):
        raise SceneError(f"{source}: emitters: use [[emitters]] tables")
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise SceneError(f"{source}: emitters[{i}]: must be a table")
        unknown = set(item) - set(EMITTER_KEYS)
        if unknown:
            raise SceneError(f"{source}: emitters[{i}].{sorted(unknown)[0]}: unknown key "
                             f"(known: {', '.join(EMITTER_KEYS)})")
        table = {k: _from_toml(v) for k, v in item.items()}
        try:
            out.append(Emitter(**table))
        except ParameterError as exc:
            if exc.field is None:
                raise SceneError(f"{source}: emitters[{i}]: {_clean(exc)}") from None
            value = table[exc.field] if exc.field in table else _default_of(Emitter, exc.field)
            raise SceneError(f"{source}: "
                             f"{_worded(f'emitters[{i}].{exc.field}', exc, value)}") from None
    return tuple(out)


def parse(data: dict, source: str = "<scene>") -> SceneConfig:
    """A SceneConfig from parsed TOML (a dict); SceneError on any problem."""
    sections = _section_map()
    checks = _type_checks()
    values: dict[str, dict] = {"sim": {}, "scene": {}, "camera": {}, "render": {}}
    if "emitters" in data and "emitter" in data:
        raise SceneError(f"{source}: [emitter] and [[emitters]]: a scene has one single "
                         "[emitter] or a list of [[emitters]], not both")
    for section, content in data.items():
        if section == "spheres":
            spheres, paths = _spheres(content, source)
            values["sim"]["spheres"] = ("spheres", spheres)
            if paths:
                values["sim"]["sphere_paths"] = ("spheres", paths)
            continue
        if section == "emitters":
            values["sim"]["emitters"] = ("emitters", _emitters(content, source))
            continue
        if section not in sections:
            known = ", ".join([*sections, "spheres", "emitters"])
            raise SceneError(f"{source}: [{section}]: unknown section (known: {known})")
        if not isinstance(content, dict):
            raise SceneError(f"{source}: {section}: must be a [{section}] table")
        for key, value in content.items():
            if key not in sections[section]:
                retired = _RETIRED.get(f"{section}.{key}")
                if retired:
                    written = _toml_value(_from_toml(value))
                    raise SceneError(f"{source}: {section}.{key} = {written}: {retired}")
                known = ", ".join(sections[section])
                raise SceneError(f"{source}: {section}.{key}: unknown key (known: {known})")
            target, name = sections[section][key]
            # The type first, named by its key: "false" is no boolean, 3 no vector. The value
            # goes on as written, so later messages show it as the file has it.
            value = _from_toml(value)
            try:
                checks[target][name](f"{section}.{key}", value)
            except ParameterError as exc:
                unit = specs(_classes()[target])[name].unit
                raise SceneError(f"{source}: {exc} [{unit}]") from None
            values[target][name] = (f"{section}.{key}", value)
    return _build(values, source)


def _from_toml(value):
    return tuple(value) if isinstance(value, list) else value


def load(path) -> SceneConfig:
    """Read and validate a scene file."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"{path}: scene file not found")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text file") from None
    except OSError as exc:
        raise SceneError(f"{path}: cannot read: {cause_of(exc)}") from None
    return parse(data, str(path))


def default() -> SceneConfig:
    """The built-in default scene."""
    return parse({}, "<default>")


# --------------------------------------------------------------------------------------------
# Writing


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"cannot write {value} to TOML")
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ValueError(f"cannot write {value!r} to TOML")


def dump(config: SceneConfig | None = None) -> str:
    """The scene as a TOML file (every key, with units as comments)."""
    config = config or default()
    objects = {"sim": config.sim, "scene": config.scene, "camera": config.camera,
               "render": config.render}
    lines = ["# pywgsmoke scene. Every key is optional: a missing key keeps the default.",
             "# Units are SI (m, kg, s), angles degrees, colours linear RGB 0..1; positions",
             "# are world space, +y up. Each key's comment: [its unit] what it sets.", ""]
    for section, keys in _section_map().items():
        if section == "emitter" and config.sim.emitters:
            continue  # the [[emitters]] below stand in its place
        lines.append(f"[{section}]")
        for key, (target, name) in keys.items():
            value = getattr(objects[target], name)
            comment = note(f"{section}.{key}")
            if value is None:
                lines.append(f"# {key} = (default)  # {comment}")
                continue
            lines.append(f"{key} = {_toml_value(value)}  # {comment}")
        lines.append("")
    for emitter in config.sim.emitters:
        lines.append("[[emitters]]")
        for key in EMITTER_KEYS:
            value = getattr(emitter, key)
            if value == ():
                continue
            lines.append(f"{key} = {_toml_value(value)}  # {note(f'emitters.{key}')}")
        lines.append("")
    paths = config.sim.sphere_paths
    for i, (center, radius) in enumerate(config.sim.spheres):
        lines += ["[[spheres]]", f"center = {_toml_value(center)}  # {note('spheres.center')}",
                  f"radius = {_toml_value(radius)}  # {note('spheres.radius')}"]
        if i < len(paths) and paths[i]:
            lines.append(f"path = {_toml_value(paths[i])}  # {note('spheres.path')}")
        lines.append("")
    return "\n".join(lines)


def replace_sim(config: SceneConfig, **changes) -> SceneConfig:
    """A copy with simulation fields changed (validated)."""
    return dataclasses.replace(config, sim=config.sim.replace(**changes))
