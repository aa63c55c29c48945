"""Scene files: TOML with sections for the simulation, emitter, wind, spheres, light,
materials, camera and render settings.

A file only names what differs from the built-in default scene. Every key is checked: an
unknown section or key is an error (a typo must not pass silently), and a bad value names its
TOML key, the value and the allowed range. ``pywgsmoke scene --dump`` prints the default as a
file to start from.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path

from .errors import ParameterError, cause_of
from .sim.params import Emitters, SimParams
from .typecheck import field_checks

# section -> TOML key -> (target object, field name). Sections mirror how people think of a
# scene; the targets are the validated dataclasses that the simulation and renderer take.
_EMITTER = {
    "position": "emitter_position", "radius": "emitter_radius", "rate": "emit_rate",
    "velocity": "emit_velocity", "jitter": "emit_jitter", "lifetime": "lifetime",
    "lifetime_jitter": "lifetime_jitter", "spacing": "emit_spacing",
    "temperature": "emit_temperature", "pattern": "emit_pattern", "spread": "emit_spread",
}
_WIND = {
    "force": "wind", "velocity": "wind_velocity", "gust": "gust", "gust_period": "gust_period",
}
_TURBULENCE = {
    "amplitude": "turbulence", "scale": "turbulence_scale", "period": "turbulence_period",
}
_LIGHT = {
    "direction": "light_direction", "color": "light_color", "intensity": "sun_intensity",
    "sun_angular_radius": "sun_angular_radius", "sun_disc_intensity": "sun_disc_intensity",
    "sky_zenith": "sky_zenith", "sky_horizon": "sky_horizon", "ambient": "ambient",
    "fog_start": "fog_start",
}
_MATERIALS = {
    "ground": "ground_color", "wall": "wall_color", "sphere": "sphere_color",
    "smoke": "smoke_color", "floor_tiles": "ground_tiles", "steam": "steam_color",
    "soot": "soot_color",
}

#: Words that may stand for a unit in HELP: a key with no physical unit says which kind of
#: number it is instead.
UNITLESS = ("dimensionless", "count", "switch", "choice", "linear RGB")

#: Every key's unit (or one of UNITLESS) and meaning, for --dump. Camera and sun angles are
#: degrees; lengths m; colours linear RGB, each channel 0..1.
HELP: dict[str, tuple[str, str]] = {
    "simulation.max_particles": ("count", "particle pool capacity"),
    "simulation.rest_density": ("kg/m^3", "rho0, the density at rest"),
    "simulation.particle_mass": ("kg", "mass of one particle"),
    "simulation.smoothing_radius": ("m", "h, the kernels' support radius"),
    "simulation.stiffness": ("J", "k of the pressure p = k (rho - rho0)"),
    "simulation.viscosity": ("Pa s", "mu"),
    "simulation.buoyancy": ("dimensionless", "b of the buoyancy f = b (rho - rho0) g"),
    "simulation.gravity": ("m/s^2", "g"),
    "simulation.dt": ("s", "largest time step"),
    "simulation.domain_min": ("m", "box lower corner"),
    "simulation.domain_max": ("m", "box upper corner"),
    "simulation.open_top": ("switch", "no lid: smoke leaving at the top is removed"),
    "simulation.restitution": ("dimensionless", "normal velocity kept on a bounce, 0..1"),
    "simulation.clamp_pressure": ("switch", "p = max(k (rho - rho0), 0)"),
    "simulation.air_drag": ("1/s", "drag toward the air's velocity (0: none, the seed's "
                            "model)"),
    "simulation.cooling": ("1/s", "rate the smoke's heat decays toward the ambient air"),
    "simulation.thermal_expansion": ("1/K", "beta of the Boussinesq buoyancy -g beta T'"),
    "simulation.dissipation": ("1/s", "rate the visible smoke amount thins, exp(-rate age)"),
    "simulation.seed": ("count", "random seed of the emission, an integer >= 0"),
    "simulation.cells_per_h": ("count", "grid cells per smoothing radius along an axis, 1..3"),
    "simulation.neighbour_list": ("switch", "the density pass lists neighbours for the force "
                                  "pass (the same sums either way)"),
    "simulation.grid_sort": ("choice", '"counting" or "bitonic", the grid build'),
    "simulation.sph_path": ("choice", '"auto" (lanes on a CPU adapter, else plain), "plain" '
                            'or "lanes"'),
    "simulation.wide_cell": ("count", "lane path: particles a cell takes to be searched in "
                             "wide groups"),
    "emitter.position": ("m", "disc centre"),
    "emitter.radius": ("m", "disc radius"),
    "emitter.rate": ("particles/s", "emission rate (0: off)"),
    "emitter.velocity": ("m/s", "the disc faces along it"),
    "emitter.jitter": ("dimensionless", "position jitter, a fraction of the spacing"),
    "emitter.lifetime": ("s", "mean lifetime of a particle"),
    "emitter.lifetime_jitter": ("s", "lifetimes are uniform in lifetime +- this"),
    "emitter.spacing": ("m", "lattice spacing (default: the rest spacing)"),
    "emitter.temperature": ("K", "above the ambient air"),
    "emitter.pattern": ("choice", '"stream" (continuous, random) or "lattice" (the seed\'s '
                        'layers)'),
    "emitter.spread": ("degrees", "half-angle of the cone of emitted velocities"),
    "wind.force": ("N/m^3", "force density on the smoke"),
    "wind.velocity": ("m/s", "the air's velocity that air_drag pulls the smoke toward"),
    "wind.gust": ("m/s", "amplitude of horizontal gusts"),
    "wind.gust_period": ("s", "typical time between gusts"),
    "turbulence.amplitude": ("m/s", "speed of the curl-noise turbulence (0: none)"),
    "turbulence.scale": ("m", "size of the eddies"),
    "turbulence.period": ("s", "time for the turbulence to change into a new field"),
    "light.direction": ("dimensionless", "toward the sun, world space, any length"),
    "light.color": ("linear RGB", "the sun's colour, each channel 0..1"),
    "light.intensity": ("dimensionless", "scales the sun's colour to HDR radiance"),
    "light.sun_angular_radius": ("degrees", "the sun disc's radius (the real sun: 0.27)"),
    "light.sun_disc_intensity": ("dimensionless", "the disc's HDR radiance, times the "
                                 "sun's colour"),
    "light.sky_zenith": ("linear RGB", "the sky's colour overhead"),
    "light.sky_horizon": ("linear RGB", "the sky's colour at the horizon"),
    "light.ambient": ("dimensionless", "sky light on surfaces and smoke, a fraction of the "
                      "sky's colour"),
    "materials.ground": ("linear RGB", "the ground plane and the box floor"),
    "materials.wall": ("linear RGB", "the box walls"),
    "materials.sphere": ("linear RGB", "the spheres"),
    "materials.smoke": ("linear RGB", "the smoke's albedo"),
    "materials.steam": ("linear RGB", "the steam material's albedo"),
    "materials.soot": ("linear RGB", "soot's albedo (and cooled fire's)"),
    "camera.target": ("m", "the point the camera circles, world space"),
    "camera.distance": ("m", "from the target"),
    "camera.yaw": ("degrees", "about +y; 0 puts the camera on the +z side"),
    "camera.pitch": ("degrees", "above the target's horizontal plane, -89..89"),
    "camera.fov": ("degrees", "vertical field of view, 1..170"),
    "camera.near": ("m", "near clip plane"),
    "camera.far": ("m", "far clip plane"),
    "render.slices": ("count", "half-angle slices a frame, 1..512"),
    "render.sprite_size": ("smoothing radii", "sprite radius (world size: this times h)"),
    "render.sprite_alpha": ("dimensionless", "one particle's opacity at its sprite's "
                            "centre, 0..1"),
    "render.shadow_alpha": ("dimensionless", "how much one particle darkens the light "
                            "buffer, 0..1"),
    "render.color_attenuation": ("dimensionless", "sunlight absorbed by the smoke per "
                                 "channel (red, green, blue), each 0..1"),
    "render.fade_start": ("dimensionless", "age fraction where the fade to transparent at "
                          "the end of life starts, 0..1"),
    "render.light_buffer_size": ("texels", "side of the light buffer"),
    "render.shadow_map_size": ("texels", "side of the shadow map"),
    "render.shaft_scale": ("dimensionless", "sun shafts' occlusion image, a fraction of "
                           "the output size"),
    "render.eye_scale": ("dimensionless", "the smoke's eye buffer, a fraction of the "
                         "output size, 0.25..1"),
    "render.shaft_samples": ("count", "sun shafts' radial blur samples a pixel"),
    "render.shaft_density": ("dimensionless", "length of the radial blur, a fraction of "
                             "the way to the sun"),
    "render.shaft_weight": ("dimensionless", "weight of a blur sample"),
    "render.shaft_decay": ("dimensionless", "falloff from one blur sample to the next, "
                           "0..1"),
    "render.shaft_exposure": ("dimensionless", "scales the shafts added to the image"),
    "render.exposure": ("dimensionless", "multiplies the HDR image before tone mapping"),
    "spheres.center": ("m", "sphere centre, world space"),
    "spheres.radius": ("m", "sphere radius"),
    "spheres.path": ("s, m", "[[time, x, y, z], ...]: keyframes of a moving sphere"),
    "emitters.shape": ("choice", '"disc", "sphere" or "box"'),
    "emitters.position": ("m", "centre, world space"),
    "emitters.radius": ("m", "disc or sphere radius"),
    "emitters.size": ("m", "box half-extents"),
    "emitters.velocity": ("m/s", "velocity of the emitted smoke (a disc faces along it)"),
    "emitters.outward": ("m/s", "speed away from the centre (a burst's: an explosion)"),
    "emitters.spread": ("degrees", "half-angle of the cone of velocities"),
    "emitters.rate": ("particles/s", "continuous emission (0: none)"),
    "emitters.bursts": ("s, count", "[[time, count], ...]: particles emitted at once"),
    "emitters.temperature": ("K", "above the ambient air (negative: cool, heavy air)"),
    "emitters.material": ("choice", '"smoke", "steam", "soot" or "fire"'),
    "emitters.lifetime": ("s", "mean lifetime of a particle"),
    "emitters.lifetime_jitter": ("s", "lifetimes are uniform in lifetime +- this"),
    "emitters.path": ("s, m", "[[time, x, y, z], ...]: keyframes of a moving source"),
    "emitters.orbit_radius": ("m", "a circle around position, horizontal (0: none)"),
    "emitters.orbit_period": ("s", "one turn of the orbit"),
}

# The renderer's keys beyond the seed's, and those whose meaning changed with them
# (pywgsmoke.render: Scene, RenderParams; docs/rendering.md).
HELP.update({
    "light.fog_start": ("m", "from the camera, where the ground starts fading into the "
                        "horizon"),
    "materials.wall": ("linear RGB", "the box walls, the smoke's backdrop"),
    "materials.floor_tiles": ("switch", "10 cm tiles on the box's floor (to measure "
                              "shadows)"),
    "render.sprite_size": ("smoothing radii", "a newborn particle's sprite radius (world "
                           "size: this times h)"),
    "render.sprite_alpha": ("dimensionless", "a newborn particle's opacity at its sprite's "
                            "centre, 0..1; with unified_extinction also the light's"),
    "render.shadow_alpha": ("dimensionless", "how much one particle darkens the light "
                            "buffer (unified_extinction = false only)"),
    "render.color_attenuation": ("dimensionless", "sunlight absorbed per channel, each 0..1 "
                                 "(unified_extinction = false only)"),
    "render.fade_in": ("s", "a newborn particle fades in over this"),
    "render.top_fade": ("m", "sprites fade out over this below an open box's top"),
    "render.lone_fade": ("dimensionless", "a particle is drawn whole once its density exceeds "
                         "a lone particle's by this fraction (0: no fade)"),
    "render.sprite_growth": ("dimensionless", "the radius grows to 1 + this over a life"),
    "render.smooth_falloff": ("switch", "(1 - r^2)^2 across a sprite; false: 1 - r^2"),
    "render.noise_erosion": ("dimensionless", "0..0.95, how much noise eats the sprites' "
                             "thin parts"),
    "render.noise_scale": ("dimensionless", "noise periods across a sprite radius"),
    "render.noise_speed": ("1/s", "noise periods a second the wisps drift"),
    "render.smoke_amount": ("switch", "opacity follows the simulation's smoke amount"),
    "render.shutter": ("s", "sprites are stretched by their motion over this (0: off)"),
    "render.soft_particles": ("switch", "spherical billboards fading into surfaces"),
    "render.unified_extinction": ("switch", "one extinction for the eye and the light"),
    "render.extinction_tint": ("dimensionless", "per-channel factor of the light's "
                               "extinction, each 0..1"),
    "render.per_pixel_light": ("switch", "light looked up per fragment; false: per "
                               "particle"),
    "render.phase_g": ("dimensionless", "Henyey-Greenstein asymmetry, -0.95..0.95 (> 0 "
                       "forward)"),
    "render.phase_back_g": ("dimensionless", "asymmetry of the second lobe"),
    "render.phase_back": ("dimensionless", "weight of the second lobe, 0..1"),
    "render.scattering_octaves": ("count", "multiple-scattering octaves, 1..4"),
    "render.ambient_occlusion": ("switch", "sky light dimmed by the smoke around"),
    "render.volume_resolution": ("count", "smoke volume cells along the box's longest side"),
    "render.light_blur": ("texels", "light-buffer blur after each slice (0: off)"),
    "render.depth_upsample": ("switch", "depth-aware upsampling of the eye buffer"),
    "render.shafts": ("choice", '"march" (in-scattering), "radial" (screen-space) or "off"'),
    "render.haze": ("1/m", "the air's in-scattering at the box's centre"),
    "render.haze_g": ("dimensionless", "the air's phase asymmetry"),
    "render.shaft_scale": ("dimensionless", "radial shafts' occlusion image, a fraction of "
                           "the output size"),
    "render.shaft_samples": ("count", "steps of the in-scattering march or the radial blur"),
    "render.tone_map": ("choice", '"agx" or "aces"'),
    "render.materials": ("switch", "particles drawn as their material (steam, soot, fire)"),
    "render.fire_temperature": ("K", "above ambient, where a fire particle glows fully"),
    "render.fire_brightness": ("dimensionless", "a fully glowing particle's radiance, HDR"),
})


def note(key: str) -> str:
    """'[unit] meaning' of a TOML key such as "camera.yaw" (KeyError when unknown)."""
    unit, meaning = HELP[key]
    return f"[{unit}] {meaning}"


@dataclass
class SceneConfig:
    """Everything a scene file sets: simulation, scene (box, spheres, light), camera, render."""

    sim: SimParams
    scene: object
    camera: object
    render: object
    source: str = "<default>"


def _section_map() -> dict[str, dict[str, tuple[str, str]]]:
    from .render.camera import OrbitCamera
    from .render.params import RenderParams

    taken = (set(_EMITTER.values()) | set(_WIND.values()) | set(_TURBULENCE.values())
             | {"spheres", "sphere_paths", "emitters"})
    sections = {
        "simulation": {f.name: ("sim", f.name) for f in fields(SimParams) if f.name not in taken},
        "emitter": {k: ("sim", v) for k, v in _EMITTER.items()},
        "wind": {k: ("sim", v) for k, v in _WIND.items()},
        "turbulence": {k: ("sim", v) for k, v in _TURBULENCE.items()},
        "light": {k: ("scene", v) for k, v in _LIGHT.items()},
        "materials": {k: ("scene", v) for k, v in _MATERIALS.items()},
        "camera": {f.name: ("camera", f.name) for f in fields(OrbitCamera)},
        "render": {f.name: ("render", f.name) for f in fields(RenderParams)},
    }
    return sections


class SceneError(ParameterError):
    """A scene file problem; the message starts with the file and the TOML key."""


def _type_checks() -> dict[str, dict]:
    """Target -> field -> the check of its annotation (pywgsmoke.typecheck)."""
    from .render.camera import OrbitCamera
    from .render.params import RenderParams
    from .render.scene import Scene

    # [[emitters]] tables are made into Emitters (checked there) before these checks run.
    sim = field_checks(SimParams, {Emitters: lambda name, value: value})
    return {"sim": sim, "scene": field_checks(Scene),
            "camera": field_checks(OrbitCamera), "render": field_checks(RenderParams)}


def _build(values: dict[str, dict], source: str) -> SceneConfig:
    from .render.camera import OrbitCamera
    from .render.params import RenderParams
    from .render.scene import Scene

    def make(sim_kw, scene_kw, cam_kw, render_kw):
        sim = SimParams(**sim_kw)
        scene = Scene.from_sim_params(sim, **scene_kw).validated()
        camera = OrbitCamera(**cam_kw)
        camera.validate()
        render = RenderParams(**render_kw)
        return SceneConfig(sim, scene, camera, render, source)

    groups = {"sim": {}, "scene": {}, "camera": {}, "render": {}}
    for target, kw in values.items():
        for name, (_key, value) in kw.items():
            groups[target][name] = value
    try:
        return make(groups["sim"], groups["scene"], groups["camera"], groups["render"])
    except ValueError as exc:
        message = _clean(exc)
        key = _key_of(message)
        raise SceneError(f"{source}: {key}: {message}" if key else f"{source}: {message}") \
            from None


def _key_of(message: str) -> str | None:
    """The TOML key of the field a validation message starts with, if any."""
    match = re.match(r"(?:RenderParams\.|scene\.|camera\.)?([a-z_]+)", message)
    if not match:
        return None
    field = match.group(1)
    prefix = message[: match.start(1)]
    target = {"RenderParams.": "render", "scene.": "scene", "camera.": "camera"}.get(prefix)
    for section, keys in _section_map().items():
        for key, (obj, name) in keys.items():
            if name == field and (target is None or obj == target):
                return f"{section}.{key}"
    return None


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


#: The keys of an [[emitters]] table: Emitter's fields, with the same names (units in HELP).
EMITTER_KEYS = ("shape", "position", "radius", "size", "velocity", "outward", "spread", "rate",
                "bursts", "temperature", "material", "lifetime", "lifetime_jitter", "path",
                "orbit_radius", "orbit_period")


def _emitters(items, source: str) -> tuple:
    from .sim.params import Emitter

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
        try:
            out.append(Emitter(**{k: _from_toml(v) for k, v in item.items()}))
        except (ValueError, TypeError) as exc:
            message = _clean(exc)
            key = message.split("=")[0].split("[")[0].split(":")[0]
            raise SceneError(f"{source}: emitters[{i}].{key}: {message}") from None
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
                known = ", ".join(sections[section])
                raise SceneError(f"{source}: {section}.{key}: unknown key (known: {known})")
            target, name = sections[section][key]
            # The type first, named by its key: "false" is no boolean, 3 no vector. The value
            # goes on as written, so later messages show it as the file has it.
            value = _from_toml(value)
            try:
                checks[target][name](f"{section}.{key}", value)
            except ParameterError as exc:
                raise SceneError(f"{source}: {exc}") from None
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
    """A copy with simulation fields changed (the scene's box and spheres follow)."""
    sim = config.sim.replace(**changes)
    from .render.scene import Scene

    keep = {f.name: getattr(config.scene, f.name) for f in fields(Scene)
            if f.name not in ("box_min", "box_max", "spheres", "open_top")}
    scene = Scene.from_sim_params(sim, **keep).validated()
    return dataclasses.replace(config, sim=sim, scene=scene)
