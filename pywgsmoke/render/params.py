"""RenderParams: the knobs of the renderer, validated once when the Renderer takes them.

Lengths are in smoothing radii (h) where noted, so the same settings suit any particle scale.
A bad value raises ParameterError (a ValueError) naming the field, the value and the allowed range.

Every technique beyond the seed's renderer has its own field, so it can be compared and timed
on its own; :meth:`RenderParams.seed_look` turns all of them off at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ..errors import ParameterError
from ..typecheck import field_checks

#: name -> (low, high, integer?) inclusive ranges
_RANGES: dict[str, tuple[float, float, bool]] = {
    "slices": (1, 512, True),
    "sprite_size": (0.05, 50.0, False),
    "sprite_alpha": (0.0, 1.0, False),
    "shadow_alpha": (0.0, 1.0, False),
    "fade_start": (0.0, 1.0, False),
    "fade_in": (0.0, 100.0, False),
    "top_fade": (0.0, 100.0, False),
    "lone_fade": (0.0, 10.0, False),
    "sprite_growth": (0.0, 20.0, False),
    "noise_erosion": (0.0, 0.95, False),
    "noise_scale": (0.05, 20.0, False),
    "noise_speed": (0.0, 10.0, False),
    "phase_g": (-0.95, 0.95, False),
    "phase_back_g": (-0.95, 0.95, False),
    "phase_back": (0.0, 1.0, False),
    "scattering_octaves": (1, 4, True),
    "volume_resolution": (8, 128, True),
    "light_blur": (0.0, 8.0, False),
    "light_buffer_size": (16, 4096, True),
    "shadow_map_size": (16, 8192, True),
    "shaft_scale": (0.05, 1.0, False),
    "eye_scale": (0.25, 1.0, False),
    "shaft_samples": (1, 256, True),
    "shaft_density": (0.0, 2.0, False),
    "shaft_weight": (0.0, 10.0, False),
    "shaft_decay": (0.0, 1.0, False),
    "shaft_exposure": (0.0, 100.0, False),
    "haze": (0.0, 10.0, False),
    "haze_g": (-0.95, 0.95, False),
    "shutter": (0.0, 1.0, False),
    "exposure": (0.0, 100.0, False),
    "fire_temperature": (1.0, 5000.0, False),
    "fire_brightness": (0.0, 1000.0, False),
}

#: name -> allowed strings
CHOICES: dict[str, tuple[str, ...]] = {
    "tone_map": ("agx", "aces"),
    "shafts": ("march", "radial", "off"),
}

#: on/off switches
_SWITCHES = ("smooth_falloff", "smoke_amount", "soft_particles", "per_pixel_light",
             "ambient_occlusion", "unified_extinction", "depth_upsample", "materials")

_COLOURS = ("color_attenuation", "extinction_tint")


@dataclass(frozen=True)
class RenderParams:
    """How the smoke and the scene are drawn.

    Slicing and buffers:

    - ``slices``: half-angle slices per frame (eye pass + light pass each), 1..512.
    - ``light_buffer_size``, ``shadow_map_size``: square texture sizes in texels.
    - ``eye_scale``: size of the eye buffer (the smoke as the camera sees it, with the scene
      depth it is tested against) as a fraction of the output size. 0.5, as in NVIDIA's smoke
      sample, quarters the fill cost of the eye slices; 1 draws the smoke at full resolution.
    - ``depth_upsample``: the composite brings the eye buffer (and the in-scattering) up to
      the output size with weights that follow the full-size scene depth (a joint bilateral
      filter, nearest depth where no low-resolution texel matches), so smoke stops at a
      sphere's full-resolution silhouette; False filters it up bilinearly.
    - ``light_blur``: after each slice's light pass the light buffer is blurred by this radius
      in light-buffer texels, as NVIDIA's sample can do: shadows soften with depth into the
      smoke (one more render pass per slice); 0 is off.

    Sprites:

    - ``sprite_size``: sprite radius of a newborn particle in smoothing radii h.
    - ``sprite_growth``: the radius grows to ``1 + sprite_growth`` times that over a particle's
      life (linearly in age / lifetime), the opacity falling as 1 / radius^2 so a particle's
      smoke is spread, not multiplied; 0 keeps every sprite the same size.
    - ``smooth_falloff``: opacity across a sprite ``(1 - r^2)^2`` (no visible rim: its slope is
      0 at the edge); False is the seed's ``1 - r^2``.
    - ``noise_erosion``: how much a 3D noise field, attached to each particle and expanding
      with its sprite, eats the sprite's thin parts into wisps (0 off, up to 0.95).
      ``noise_scale``: noise periods across a sprite's radius. ``noise_speed``: how fast each
      particle's noise drifts through the field (noise periods per second), so the wisps
      evolve instead of sliding.
    - ``sprite_alpha``: opacity of a newborn particle at its sprite's centre.
    - ``smoke_amount``: the opacity follows the particle's ``smoke`` (the simulation's
      dissipation; 1 at emission); False ignores it.
    - ``fade_start``: age fraction (1 - lifetime_left / lifetime) where the opacity starts its
      linear fade to zero at the end of life. ``fade_in``: seconds over which a newborn
      particle fades in (0: it appears at once). ``top_fade``: below an open box's top
      (``Scene.open_top``), where the simulation removes the smoke, sprites fade out over this
      many m instead of vanishing there (0: they vanish). ``lone_fade``: a particle with
      few neighbours stands for a wisp thinner than the simulation resolves, and drawn whole
      its sprite is a lone ball beside the plume: its opacity fades in with its SPH density's
      excess over its own kernel's self term (a particle alone), reaching full opacity at
      ``1 + lone_fade`` times that self term (0: every particle drawn whole).
    - ``shutter``: sprites are stretched along their velocity across the view (and the sun's
      view) by the distance they move in this many seconds, their opacity spread over the
      longer sprite: motion blur for moving smoke; 0 is off.
    - ``soft_particles``: spherical billboards: a sprite's opacity is the part of its sphere
      in front of the opaque scene (and beyond the near plane), so it fades into spheres,
      floor and walls instead of being cut; False is a hard depth test.

    Light:

    - ``unified_extinction``: one extinction per particle, ``-ln(1 - sprite_alpha)`` at its
      centre, drives both the eye's opacity and the sunlight it removes (per channel times
      ``extinction_tint``, near grey). False: the seed's two independent opacities,
      ``sprite_alpha`` for the eye and ``shadow_alpha * color_attenuation`` for the light.
    - ``per_pixel_light``: the light buffer, the shadow map and the ambient volume looked up
      at each fragment's point on its sprite; False lights a particle once at its centre.
    - ``phase_g``: Henyey-Greenstein asymmetry of the smoke's scattering (0 isotropic, > 0
      forward: backlit thin smoke glows). ``phase_back`` of the light goes to a second lobe
      of asymmetry ``phase_back_g`` (backward when negative), so front-lit smoke is not dull.
    - ``scattering_octaves``: multiple scattering approximated by this many octaves of the
      single-scattering term (Wrenninge 2015), each with half the extinction, half the
      asymmetry and half the weight of the one before: thick smoke gets a soft bright core
      instead of a black one; 1 is single scattering.
    - ``ambient_occlusion``: the sky light reaching the smoke (and the floor, spheres and
      walls) is darkened by the smoke above and around it, from a coarse volume of the
      smoke's extinction (``volume_resolution`` cells along the box's longest side); False
      lights every particle by the whole sky.
    - ``materials``: each particle drawn as its material (the emitter's: the scene's smoke,
      white steam, dark soot of high extinction, fire); False draws every one as the scene's
      smoke. A fire particle glows while it is hot, with a blackbody-like colour and the
      radiance ``fire_brightness`` (HDR, times the sun's scale) at ``fire_temperature`` K
      above the ambient air (falling as the fourth power of its temperature below that), and
      turns into soot as it cools.

    Post:

    - ``shafts``: light in the air. ``"march"``: in-scattering by ray-marching the shadow map,
      the light buffer and the smoke volume at the eye buffer's size, so the shadows of the
      smoke and the spheres show in the air from any view; ``haze`` is the air's scattering
      coefficient (1/m), ``haze_g`` its phase asymmetry, ``shaft_samples`` the steps.
      ``"radial"``: the seed's screen-space radial blur toward the sun (GPU Gems 3 ch. 13):
      ``shaft_scale`` of the output, ``shaft_samples``, ``shaft_density``, ``shaft_weight``,
      ``shaft_decay``, ``shaft_exposure``. ``"off"``: none.
    - ``tone_map``: ``"agx"`` (a log-encoded sigmoid with a long shoulder: lit smoke keeps its
      gradation) or ``"aces"`` (the seed's Narkowicz fit). ``exposure`` multiplies the HDR
      image before it.
    """

    slices: int = 64
    sprite_size: float = 2.6
    sprite_alpha: float = 0.15
    shadow_alpha: float = 0.08
    color_attenuation: tuple[float, float, float] = (0.5, 0.75, 1.0)
    fade_start: float = 0.85
    fade_in: float = 0.3
    top_fade: float = 0.5
    lone_fade: float = 0.35
    sprite_growth: float = 1.2
    smooth_falloff: bool = True
    noise_erosion: float = 0.75
    noise_scale: float = 0.5
    noise_speed: float = 0.1
    smoke_amount: bool = True
    shutter: float = 1.0 / 60.0
    soft_particles: bool = True
    unified_extinction: bool = True
    extinction_tint: tuple[float, float, float] = (0.96, 0.98, 1.0)
    per_pixel_light: bool = True
    phase_g: float = 0.6
    phase_back_g: float = -0.3
    phase_back: float = 0.3
    scattering_octaves: int = 3
    ambient_occlusion: bool = True
    volume_resolution: int = 40
    light_blur: float = 0.0
    light_buffer_size: int = 256
    shadow_map_size: int = 1024
    eye_scale: float = 0.5
    depth_upsample: bool = True
    shafts: str = "march"
    haze: float = 0.04
    haze_g: float = 0.55
    shaft_scale: float = 0.5
    shaft_samples: int = 48
    shaft_density: float = 0.9
    shaft_weight: float = 0.5
    shaft_decay: float = 0.95
    shaft_exposure: float = 0.12
    tone_map: str = "agx"
    exposure: float = 1.0
    materials: bool = True
    fire_temperature: float = 150.0
    fire_brightness: float = 3.0

    @classmethod
    def seed_look(cls, **changes) -> RenderParams:
        """The seed's renderer: every technique above it off, its defaults (32 slices, discs
        with ``1 - r^2``, lit at their centres, two opacities, a hard depth test, bilinear
        upsampling, radial shafts, ACES), for side-by-side comparisons. ``changes`` override
        single fields."""
        seed = dict(
            slices=32, sprite_size=1.6, sprite_alpha=0.12, shadow_alpha=0.08,
            color_attenuation=(0.5, 0.75, 1.0), fade_start=0.5, fade_in=0.0, top_fade=0.0,
            lone_fade=0.0, sprite_growth=0.0, smooth_falloff=False, noise_erosion=0.0,
            smoke_amount=False,
            shutter=0.0, soft_particles=False, unified_extinction=False,
            per_pixel_light=False, phase_g=0.0, phase_back=0.0, scattering_octaves=1,
            ambient_occlusion=False, light_blur=0.0, depth_upsample=False, shafts="radial",
            shaft_samples=64, tone_map="aces", exposure=1.0, materials=False,
        )
        return cls(**{**seed, **changes})

    def __post_init__(self) -> None:
        for f in fields(self):
            name = f"RenderParams.{f.name}"
            try:
                value = _FIELD_CHECKS[f.name](name, getattr(self, f.name))
            except ParameterError as exc:
                if f.name not in _RANGES:
                    raise
                raise ParameterError(f"{exc} in {_RANGES[f.name][0]}..{_RANGES[f.name][1]}") \
                    from None
            if f.name in _COLOURS:
                if not all(math.isfinite(x) and 0.0 <= x <= 1.0 for x in value):
                    raise ParameterError(f"{name}={value!r} must be 3 numbers in 0..1")
            elif f.name in CHOICES:
                if value not in CHOICES[f.name]:
                    raise ParameterError(f"{name}={value!r}: one of {', '.join(CHOICES[f.name])}")
            elif f.name not in _SWITCHES:
                low, high, _ = _RANGES[f.name]
                if not (math.isfinite(value) and low <= value <= high):
                    raise ParameterError(f"{name}={value!r} outside {low}..{high}")
            object.__setattr__(self, f.name, value)

    def with_(self, **changes) -> RenderParams:
        """A validated copy with some fields changed."""
        return replace(self, **changes)

    @property
    def sprite_growth_max(self) -> float:
        """The largest sprite radius over a particle's life, in newborn radii."""
        return 1.0 + self.sprite_growth

    @property
    def extinction(self) -> float:
        """Optical depth of a newborn particle at its sprite's centre: -ln(1 - sprite_alpha),
        ``sprite_alpha`` at most 0.999 (an optical depth of 6.9)."""
        return -math.log1p(-min(self.sprite_alpha, 0.999))


# Integers must be ints and numbers real numbers (pywgsmoke.typecheck), before the ranges.
_FIELD_CHECKS = field_checks(RenderParams)
