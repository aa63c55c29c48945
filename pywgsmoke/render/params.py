"""RenderParams: the knobs of the renderer, validated once when the Renderer takes them.

Lengths are in smoothing radii (h) where noted, so the same settings suit any particle scale.
A bad value raises ParameterError (a ValueError) naming the field, the value and the allowed range.

Every technique beyond the report's renderer has its own field, so it can be compared and
timed on its own; :meth:`RenderParams.report_look` turns all of them off at once.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..spec import Params, param


@dataclass(frozen=True)
class RenderParams(Params):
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
      0 at the edge); False is the report's ``1 - r^2``.
    - ``noise_erosion``: how much a 3D noise field, attached to each particle and expanding
      with its sprite, eats the sprite's thin parts into wisps (0 off, up to 0.95).
      ``noise_scale``: noise periods across a sprite's radius. ``noise_speed``: how fast each
      particle's noise drifts through the field (noise periods per second), so the wisps
      evolve instead of sliding.
    - ``edge_detail``: detail at the smoke's edge from one 3D noise field in world space that
      every sprite samples where its fragment lies, so overlapping sprites cut the same holes
      and the detail survives their sum (a particle's own noise averages away under its
      neighbours'): its fBm (``detail_octaves`` octaves, the first with a tile of
      ``detail_size`` h) eats up to this much of a sprite's density where the noise is high, so
      no sprite keeps a round outline. The field follows the flow: each sprite samples it
      displaced against its particle's velocity over a cycle of ``detail_period`` s, two
      cycles half a period apart blended (flow noise), so the detail moves with the smoke
      instead of the smoke sliding through it. ``edge_sharpness`` scales a sprite's density
      (after the falloff and the erosion), clamped to 1: a flatter middle and a harder edge.
      ``fine_edge``: where the eye buffer is smaller than the output (``eye_scale`` < 1), it
      cannot hold the detail's finest octaves; the eye pass also writes where the smoke it
      draws is (its mean view depth, weighted as its colour is) and the composite evaluates
      the detail there for each output pixel and for the eye buffer's texel, and scales the
      smoke's optical depth by their ratio where it is partly clear: its edge at the output's
      resolution, at a quarter of the fill a full-size eye buffer costs. That finest band is
      read on the plane facing the camera and does not follow the flow (a pixel's mean depth
      and velocity jump as particles enter and leave it, and it would flicker).
    - ``sprite_alpha``: opacity of a newborn particle at its sprite's centre.
    - ``smoke_amount``: the opacity follows the particle's ``smoke`` (the simulation's
      dissipation; 1 at emission); False ignores it.
    - ``fade_start``: age fraction (1 - lifetime_left / lifetime) where the opacity starts its
      linear fade to zero at the end of life. ``fade_in``: seconds over which a newborn particle
      fades in (0: it appears at once). ``top_fade``: below the top of the release region
      above a box without a ceiling (the source's ``world.release_max``), where the simulation
      removes the smoke, sprites fade out over this many m instead of vanishing there (0: they
      vanish). ``lone_fade``: a particle with few neighbours
      stands for a wisp thinner than the simulation resolves, and drawn whole its sprite is a lone
      ball beside the plume: its opacity fades in with its SPH density's excess over its own
      kernel's self term (a particle alone), reaching full opacity at ``1 + lone_fade`` times that
      self term (0: every particle drawn whole).
    - ``shutter``: sprites are stretched along their velocity across the view (and the sun's
      view) by the distance they move in this many seconds, their opacity spread over the
      longer sprite: motion blur for moving smoke; 0 is off.
    - ``soft_particles``: spherical billboards: a sprite's opacity is the part of its sphere
      in front of the opaque scene (and beyond the near plane), so it fades into spheres,
      floor and walls instead of being cut; False is a hard depth test.

    Light:

    - ``unified_extinction``: one extinction per particle, ``-ln(1 - sprite_alpha)`` at its
      centre, drives both the eye's opacity and the sunlight it removes (per channel times
      ``extinction_tint``, near grey). False: the report's two independent opacities,
      ``sprite_alpha`` for the eye and ``shadow_alpha * color_attenuation`` for the light.
    - ``per_pixel_light``: the light buffer, the shadow map and the ambient volume looked up
      at each fragment's point on its sprite; False lights a particle once at its centre.
    - ``phase_g``: Henyey-Greenstein asymmetry of the smoke's scattering (0 isotropic, > 0
      forward: backlit thin smoke glows). ``phase_back`` of the light goes to a second lobe
      of asymmetry ``phase_back_g`` (backward when negative), so front-lit smoke is not dull.
    - ``scattering_octaves``: multiple scattering approximated by this many octaves of the
      single-scattering term (Wrenninge 2015), each with half the extinction and half the
      asymmetry of the one before and ``scattering_weight`` times its weight: thick smoke
      gets a soft bright core instead of a black one, the less the lower the weight (so a
      side-lit core can stay darker than its thin parts); 1 is single scattering.
    - ``self_shadow``, ``sky_from_above``, ``powder``: light with form. A slice does not
      shadow itself, so a particle's own smoke never darkens its far side: ``self_shadow``
      dims the sun at each fragment by the particle's optical depth along the chord of its
      sphere toward the sun (times this factor), so each puff has a lit and a shaded side.
      ``sky_from_above``: the sky light falls on the sphere's surface facing the camera from
      above (zenith-blue on top, the horizon's colour at the sides) and the sunlit ground's
      bounce from below, so the undersides of the smoke are darker than its tops.
      ``powder``: beer-powder (Schneider 2015), ``1 - exp(-2 d)`` at optical depth d toward
      the sun, blended in by this much as the view turns away from the sun: smoke just inside
      its sunlit surface is darker than deeper in, so creases and billows read.
    - ``ambient_occlusion``: the sky light reaching the smoke (and the floor, spheres and
      walls) is darkened by the smoke above and around it, from a coarse volume of the
      smoke's extinction (``volume_resolution`` cells along the box's longest side); False
      lights every particle by the whole sky.
    - ``materials``: each particle drawn as its material (the emitter's: the scene's smoke,
      white steam, dark soot of high extinction, fire); False draws every one as the scene's
      smoke. A fire particle glows while it is hot, with a blackbody-like colour and the
      radiance ``fire_brightness`` (HDR, times the sun's scale) at ``fire_temperature`` K
      above the ambient air (falling as the fourth power of its temperature below that), and
      turns into soot as it cools. ``fire_light``: the glowing particles light the scene and
      the smoke: every frame the GPU reduces them to a point light per fire (the nearest of
      the source's fire emitters takes each; at most four), at their glow's centre, with its
      spread and its radiant intensity (each particle's radiance over the opaque part of its
      sprite, held to what the glow's silhouette can emit where it overlaps itself), times
      this; it flickers as the glow does. 0 is off.

    Post:

    - ``shafts``: light in the air. ``"march"``: in-scattering by ray-marching the shadow map,
      the light buffer and the smoke volume at the eye buffer's size, so the shadows of the
      smoke and the spheres show in the air from any view; ``haze`` is the air's scattering
      coefficient (1/m), ``haze_g`` its phase asymmetry, ``shaft_samples`` the steps.
      ``"radial"``: the report's screen-space radial blur toward the sun (GPU Gems 3 ch. 13):
      ``shaft_scale`` of the output, ``shaft_samples``, ``shaft_density``, ``shaft_weight``,
      ``shaft_decay``, ``shaft_exposure``. ``"off"``: none.
    - ``tone_map``: ``"agx"`` (a log-encoded sigmoid with a long shoulder: lit smoke keeps its
      gradation) or ``"aces"`` (the report's Narkowicz fit). ``exposure`` multiplies the HDR
      image before it. ``tone_contrast``: the curve's display-encoded output raised to this
      power (as AgX's "punchy" look): above 1 the mid-tones darken while black and white stay,
      so nothing clips.
    """

    slices: int = param(
        64, unit="count", low=1, high=512, panel=(1, 512), change="pipeline",
        doc="half-angle slices a frame")
    sprite_size: float = param(
        2.6, unit="smoothing radii", low=0.05, high=50.0, panel=(0.2, 5.0),
        doc="a newborn particle's sprite radius (world size: this times h)")
    sprite_alpha: float = param(
        0.5, unit="dimensionless", low=0.0, high=1.0, panel=(0.0, 1.0),
        doc="a newborn particle's opacity at its sprite's centre; with unified_extinction also the"
            " light's")
    shadow_alpha: float = param(
        0.08, unit="dimensionless", low=0.0, high=1.0, panel=(0.0, 0.5),
        doc="how much one particle darkens the light buffer (unified_extinction = false only)")
    color_attenuation: tuple[float, float, float] = param(
        (0.5, 0.75, 1.0), unit="dimensionless", low=0.0, high=1.0,
        doc="sunlight absorbed per channel (unified_extinction = false only)")
    fade_start: float = param(
        0.85, unit="dimensionless", low=0.0, high=1.0,
        doc="age fraction where the fade to transparent at the end of life starts",
        panel=(0.0, 1.0))
    fade_in: float = param(
        0.3, unit="s", low=0.0, high=100.0,
        doc="a newborn particle fades in over this")
    top_fade: float = param(
        0.5, unit="m", low=0.0, high=100.0,
        doc="sprites fade out over this below where rising smoke is released")
    lone_fade: float = param(
        0.35, unit="dimensionless", low=0.0, high=10.0,
        doc="a particle is drawn whole once its density exceeds a lone particle's by this fraction"
            " (0: no fade)")
    sprite_growth: float = param(
        1.2, unit="dimensionless", low=0.0, high=20.0,
        doc="the radius grows to 1 + this over a life", panel=(0.0, 4.0))
    smooth_falloff: bool = param(
        True, unit="switch",
        doc="(1 - r^2)^2 across a sprite; false: 1 - r^2")
    noise_erosion: float = param(
        0.0, unit="dimensionless", low=0.0, high=0.95,
        doc="how much noise eats the sprites' thin parts", panel=(0.0, 0.95))
    noise_scale: float = param(
        0.5, unit="dimensionless", low=0.05, high=20.0,
        doc="noise periods across a sprite radius")
    noise_speed: float = param(
        0.1, unit="1/s", low=0.0, high=10.0,
        doc="noise periods a second the wisps drift")
    edge_detail: float = param(
        0.55, unit="dimensionless", low=0.0, high=0.98, panel=(0.0, 0.98),
        doc="how much of a sprite's edge the world-space detail noise cuts away (0: off)")
    detail_size: float = param(
        16.0, unit="smoothing radii", low=0.5, high=1000.0,
        doc="the detail noise tile's side, its features 1/2 to 1/16 of it")
    detail_octaves: int = param(
        3, unit="count", low=1, high=4, change="pipeline",
        doc="octaves of the detail noise, each 1/2.9 the size and half the weight")
    detail_period: float = param(
        0.5, unit="s", low=0.01, high=100.0,
        doc="the detail noise's flow cycle: it follows each particle's motion over this")
    fine_edge: bool = param(
        True, unit="switch", panel=True, change="pipeline",
        doc="the detail finer than a smaller eye buffer put back at the output's pixels")
    edge_sharpness: float = param(
        1.0, unit="dimensionless", low=1.0, high=20.0, panel=(1.0, 8.0),
        doc="a sprite's density times this, clamped to 1: a flatter middle and a harder edge")
    smoke_amount: bool = param(
        True, unit="switch",
        doc="opacity follows the simulation's smoke amount")
    shutter: float = param(
        1.0 / 60.0, unit="s", low=0.0, high=1.0,
        doc="sprites are stretched by their motion over this (0: off)")
    soft_particles: bool = param(
        True, unit="switch",
        doc="spherical billboards fading into surfaces", panel=True)
    unified_extinction: bool = param(
        True, unit="switch",
        doc="one extinction for the eye and the light")
    extinction_tint: tuple[float, float, float] = param(
        (0.96, 0.98, 1.0), unit="dimensionless", low=0.0, high=1.0,
        doc="per-channel factor of the light's extinction")
    per_pixel_light: bool = param(
        True, unit="switch",
        doc="light looked up per fragment; false: per particle")
    phase_g: float = param(
        0.45, unit="dimensionless", low=-0.95, high=0.95,
        doc="Henyey-Greenstein asymmetry (> 0 forward)", panel=(-0.9, 0.9))
    phase_back_g: float = param(
        -0.3, unit="dimensionless", low=-0.95, high=0.95,
        doc="asymmetry of the second lobe")
    phase_back: float = param(
        0.3, unit="dimensionless", low=0.0, high=1.0,
        doc="weight of the second lobe")
    scattering_octaves: int = param(
        2, unit="count", low=1, high=4, change="pipeline",
        doc="multiple-scattering octaves")
    self_shadow: float = param(
        4.0, unit="dimensionless", low=0.0, high=20.0, panel=(0.0, 8.0),
        doc="a particle's shadow on its own far side, times its optical depth (0: off)")
    sky_from_above: bool = param(True, unit="switch", panel=True,
                                 doc="sky light from above, the ground's bounce from below, on "
                                 "each sprite's sphere")
    powder: float = param(
        0.5, unit="dimensionless", low=0.0, high=1.0, panel=(0.0, 1.0),
        doc="beer-powder darkening of smoke just inside its sunlit side, away from the sun")
    scattering_weight: float = param(
        0.3, unit="dimensionless", low=0.0, high=1.0, panel=(0.0, 1.0),
        doc="each multiple-scattering octave's weight over the one before")
    ambient_occlusion: bool = param(True, unit="switch", panel=True,
                                    doc="sky light dimmed by the smoke around")
    scene_antialias: bool = param(True, unit="switch", panel=True,
                                  doc="the opaque scene's edges (spheres, walls, the horizon) "
                                  "anti-aliased: four rays a pixel, their mean where they meet "
                                  "another surface or a jump in distance")
    volume_resolution: int = param(
        40, unit="count", low=8, high=128, change="rebuild",
        doc="smoke volume cells along the box's longest side")
    light_blur: float = param(
        0.0, unit="texels", low=0.0, high=8.0,
        doc="light-buffer blur after each slice (0: off)", panel=(0.0, 4.0))
    light_buffer_size: int = param(
        256, unit="texels", low=16, high=4096, change="rebuild",
        doc="side of the light buffer")
    shadow_map_size: int = param(
        1024, unit="texels", low=16, high=8192, change="rebuild",
        doc="side of the shadow map")
    eye_scale: float = param(
        0.5, unit="dimensionless", low=0.25, high=1.0, change="rebuild",
        doc="the smoke's eye buffer, a fraction of the output size, 0.25..1")
    depth_upsample: bool = param(
        True, unit="switch",
        doc="depth-aware upsampling of the eye buffer")
    shafts: str = param(
        "march", unit="choice", choices=("march", "radial", "off"),
        doc="\"march\" (in-scattering), \"radial\" (screen-space) or \"off\"", panel=True)
    haze: float = param(
        0.04, unit="1/m", low=0.0, high=10.0,
        doc="the air's in-scattering at the box's centre", panel=(0.0, 0.3))
    haze_g: float = param(
        0.55, unit="dimensionless", low=-0.95, high=0.95,
        doc="the air's phase asymmetry")
    shaft_scale: float = param(
        0.5, unit="dimensionless", low=0.05, high=1.0, change="rebuild",
        doc="radial shafts' occlusion image, a fraction of the output size")
    shaft_samples: int = param(
        48, unit="count", low=1, high=256, change="pipeline",
        doc="steps of the in-scattering march or the radial blur")
    shaft_density: float = param(
        0.9, unit="dimensionless", low=0.0, high=2.0,
        doc="length of the radial blur, a fraction of the way to the sun")
    shaft_weight: float = param(
        0.5, unit="dimensionless", low=0.0, high=10.0,
        doc="weight of a blur sample")
    shaft_decay: float = param(
        0.95, unit="dimensionless", low=0.0, high=1.0,
        doc="falloff from one blur sample to the next")
    shaft_exposure: float = param(
        0.12, unit="dimensionless", low=0.0, high=100.0, panel=(0.0, 1.0),
        doc="scales the shafts added to the image")
    tone_map: str = param(
        "agx", unit="choice", choices=("agx", "aces"), change="pipeline",
        doc="\"agx\" or \"aces\"", panel=True)
    exposure: float = param(
        1.1, unit="dimensionless", low=0.0, high=100.0, panel=(0.1, 5.0), change="pipeline",
        doc="multiplies the HDR image before tone mapping")
    tone_contrast: float = param(
        1.3, unit="dimensionless", low=0.5, high=3.0, panel=(0.5, 2.5), change="pipeline",
        doc="a power of the tone curve's display values: mid-tones darker above 1, no clipping")
    materials: bool = param(
        True, unit="switch",
        doc="particles drawn as their material (steam, soot, fire)", panel=True)
    fire_temperature: float = param(
        150.0, unit="K", low=1.0, high=5000.0,
        doc="above ambient, where a fire particle glows fully")
    fire_light: float = param(
        2.0, unit="dimensionless", low=0.0, high=100.0, panel=(0.0, 4.0),
        doc="the fire's light on the scene and the smoke, over its glow's radiant intensity "
            "(0: off)")
    fire_brightness: float = param(
        3.0, unit="dimensionless", low=0.0, high=1000.0,
        doc="a fully glowing particle's radiance, HDR")

    SECTION = "render"

    @classmethod
    def report_look(cls, **changes) -> RenderParams:
        """The report's renderer: every technique above it off, its defaults (32 slices, discs
        with ``1 - r^2``, lit at their centres, two opacities, a hard depth test, bilinear
        upsampling, radial shafts, ACES), for side-by-side comparisons. ``changes`` override
        single fields."""
        report = dict(
            slices=32, sprite_size=1.6, sprite_alpha=0.12, shadow_alpha=0.08,
            color_attenuation=(0.5, 0.75, 1.0), fade_start=0.5, fade_in=0.0, top_fade=0.0,
            lone_fade=0.0, sprite_growth=0.0, smooth_falloff=False, noise_erosion=0.0,
            edge_detail=0.0, edge_sharpness=1.0, fine_edge=False, self_shadow=0.0,
            sky_from_above=False, powder=0.0, smoke_amount=False,
            shutter=0.0, soft_particles=False, unified_extinction=False,
            per_pixel_light=False, phase_g=0.0, phase_back=0.0, scattering_octaves=1,
            ambient_occlusion=False, light_blur=0.0, depth_upsample=False, shafts="radial",
            scene_antialias=False,
            shaft_samples=64, tone_map="aces", exposure=1.0, materials=False, tone_contrast=1.0,
            fire_light=0.0,
        )
        return cls(**{**report, **changes})

    @classmethod
    def seed_look(cls, **changes) -> RenderParams:
        """Deprecated name of :meth:`report_look`."""
        warnings.warn("RenderParams.seed_look() is now RenderParams.report_look()",
                      DeprecationWarning, stacklevel=2)
        return cls.report_look(**changes)

    def with_(self, **changes) -> RenderParams:
        """Deprecated name of :meth:`replace`."""
        warnings.warn("RenderParams.with_() is now RenderParams.replace()", DeprecationWarning,
                      stacklevel=2)
        return self.replace(**changes)

    @property
    def sprite_growth_max(self) -> float:
        """The largest sprite radius over a particle's life, in newborn radii."""
        return 1.0 + self.sprite_growth

    @property
    def extinction(self) -> float:
        """Optical depth of a newborn particle at its sprite's centre: -ln(1 - sprite_alpha),
        ``sprite_alpha`` at most 0.999 (an optical depth of 6.9)."""
        return -math.log1p(-min(self.sprite_alpha, 0.999))
