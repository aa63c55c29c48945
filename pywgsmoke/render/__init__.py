"""The render graph: half-angle slicing with a light buffer, shadow maps, sun shafts, composite.

``Renderer(device, size, scene, params).render(source, camera, target=None)``; see
docs/rendering.md for the method, the blend modes and the coordinate spaces.
"""

from ..gpu import FrameTimer
from .params import RenderParams
from .particles import ParticleSet
from .renderer import Renderer

__all__ = ["FrameTimer", "ParticleSet", "RenderParams", "Renderer"]
