"""RenderParams: the knobs of the renderer, validated once when the Renderer takes them.

Lengths are in smoothing radii (h) where noted, so the same settings suit any particle scale.
A bad value raises ParameterError (a ValueError) naming the field, the value and the allowed range.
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
    "light_buffer_size": (16, 4096, True),
    "shadow_map_size": (16, 8192, True),
    "shaft_scale": (0.05, 1.0, False),
    "eye_scale": (0.25, 1.0, False),
    "shaft_samples": (1, 256, True),
    "shaft_density": (0.0, 2.0, False),
    "shaft_weight": (0.0, 10.0, False),
    "shaft_decay": (0.0, 1.0, False),
    "shaft_exposure": (0.0, 100.0, False),
    "exposure": (0.0, 100.0, False),
}


@dataclass(frozen=True)
class RenderParams:
    """How the smoke and the scene are drawn.

    - ``slices``: half-angle slices per frame (eye pass + light pass each), 1..512.
    - ``sprite_size``: sprite radius in smoothing radii h (world size = sprite_size * h).
    - ``sprite_alpha``: opacity of one particle at its sprite's centre, before the age fade.
    - ``shadow_alpha``: how much one particle darkens the light buffer (times
      ``color_attenuation``).
    - ``color_attenuation``: per-channel absorption of sunlight by smoke, each 0..1 (more blue
      than red absorbed gives warm light deep in the cloud).
    - ``fade_start``: age fraction (1 - lifetime_left / lifetime) where the alpha starts its
      linear fade to zero at the end of life.
    - ``light_buffer_size``, ``shadow_map_size``: square texture sizes in texels.
    - ``shaft_*``: sun shafts (GPU Gems 3 ch. 13): occlusion image scale (of the output size),
      radial blur samples, density, weight, decay and the exposure of the added result.
    - ``exposure``: multiplies the HDR image before tone mapping.
    - ``eye_scale``: size of the eye buffer (the smoke as the camera sees it, with the scene
      depth it is tested against) as a fraction of the output size; the composite filters it
      up. 0.5, as in NVIDIA's smoke sample, quarters the fill cost of the eye slices, which
      dominate a frame on fill-bound adapters; 1 draws the smoke at full resolution.
    """

    slices: int = 32
    sprite_size: float = 1.6
    sprite_alpha: float = 0.12
    shadow_alpha: float = 0.08
    color_attenuation: tuple[float, float, float] = (0.5, 0.75, 1.0)
    fade_start: float = 0.5
    light_buffer_size: int = 256
    shadow_map_size: int = 1024
    shaft_scale: float = 0.5
    eye_scale: float = 0.5
    shaft_samples: int = 64
    shaft_density: float = 0.9
    shaft_weight: float = 0.5
    shaft_decay: float = 0.95
    shaft_exposure: float = 0.12
    exposure: float = 1.0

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
            if f.name == "color_attenuation":
                if not all(math.isfinite(x) and 0.0 <= x <= 1.0 for x in value):
                    raise ParameterError(f"{name}={value!r} must be 3 numbers in 0..1")
            else:
                low, high, _ = _RANGES[f.name]
                if not (math.isfinite(value) and low <= value <= high):
                    raise ParameterError(f"{name}={value!r} outside {low}..{high}")
            object.__setattr__(self, f.name, value)

    def with_(self, **changes) -> RenderParams:
        """A validated copy with some fields changed."""
        return replace(self, **changes)


# Integers must be ints and numbers real numbers (pywgsmoke.typecheck), before the ranges.
_FIELD_CHECKS = field_checks(RenderParams)
