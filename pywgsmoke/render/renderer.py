"""Renderer: the passes of one frame, in order (``Renderer.passes``).

half-vector sort -> shadow map -> smoke volume -> scene depth -> slices (eye + light,
alternating, the light buffer optionally blurred after each) -> scene colour (shadow map,
light buffer, smoke volume) -> in-scattering or sun shafts -> HDR composite (depth-aware
upsampling) -> tone map into the target. Each pass names what it reads and writes
(:mod:`.passes`); docs/design.md shows the list.

Everything that can be made once is made in ``__init__`` (pipelines) or in the passes'
``bind`` on the first frame of a new particle buffer / size (bind groups, pass descriptors);
a frame writes one uniform block and records the passes into one command encoder.
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from ..sim.layout import PARTICLE_DTYPE
from ..sim.params import MATERIALS
from ..sim.uniforms import self_density
from ..sim.world import World
from ..spec import specs
from .composite import VIEWS, CompositePass
from .firelight import FireLightPass
from .frame import MAX_FIRE_LIGHTS, FrameState, fine_edge_on, particle_opacity, volume_grid
from .graph import OUTPUT_FORMAT, RenderGraph, check_size
from .inscatter import InScatterPass
from .opaque import SceneColorPass, SceneDepthPass
from .params import RenderParams
from .passes import FrameInputs, check_order
from .shadow import ShadowMapPass
from .shafts import SunShaftsPass
from .slices import SlicePass
from .sorting import HalfVectorSort, SortPass
from .volume import SmokeVolumePass


def _check_source(device, source) -> tuple[int, float, float, float, float]:
    """(capacity, lifetime s, smoothing radius m, a lone particle's density kg/m^3 or 0 where
    the source's params have no ``particle_mass``, a particle's opacity over the reference
    particle's or 1 where they have no ``particle_mass`` and ``rest_density``) of a particle
    source, or ValueError."""
    for name in ("device", "particle_buffer", "capacity", "params", "world"):
        if not hasattr(source, name):
            raise ValueError(f"particle source {type(source).__name__} has no .{name}")
    if source.device is not device:
        raise ValueError("particle source lives on another device than the renderer")
    if not isinstance(source.world, World):
        raise ValueError(f"particle source .world={source.world!r} must be a "
                         "pywgsmoke.sim.World")
    capacity = source.capacity
    if isinstance(capacity, bool) or not isinstance(capacity, int | np.integer) or capacity < 0:
        raise ValueError(f"particle source capacity={capacity!r} must be an int >= 0")
    buf = source.particle_buffer
    if not isinstance(buf, wgpu.GPUBuffer) or not buf.usage & wgpu.BufferUsage.STORAGE:
        raise ValueError("particle source .particle_buffer must be a GPUBuffer with STORAGE usage")
    record = PARTICLE_DTYPE.itemsize
    if buf.size < record * int(capacity):
        raise ValueError(f"particle buffer holds {buf.size} bytes, below capacity={capacity} x "
                         f"{record}")
    lifetime = float(source.params.lifetime)
    radius = float(source.params.smoothing_radius)
    if not (math.isfinite(lifetime) and lifetime > 0):
        raise ValueError(f"source params.lifetime={lifetime!r} must be finite and > 0")
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"source params.smoothing_radius={radius!r} must be finite and > 0")
    mass = getattr(source.params, "particle_mass", None)
    alone = 0.0
    if mass is not None:
        mass = float(mass)
        if not (math.isfinite(mass) and mass > 0):
            raise ValueError(f"source params.particle_mass={mass!r} must be finite and > 0")
        alone = self_density(mass, radius)
    rest = getattr(source.params, "rest_density", None)
    opacity = 1.0
    if mass is not None and rest is not None:
        rest = float(rest)
        if not (math.isfinite(rest) and rest > 0):
            raise ValueError(f"source params.rest_density={rest!r} must be finite and > 0")
        opacity = particle_opacity(mass, rest, radius)
    return int(capacity), lifetime, radius, alone, opacity


def _source_time(source) -> float:
    """The source's simulated time (s; 0 where it has none), or ValueError."""
    t = getattr(source, "time", 0.0)
    if isinstance(t, bool) or not isinstance(t, int | float | np.integer | np.floating):
        raise ValueError(f"particle source time={t!r} must be a number of seconds")
    t = float(t)
    if not math.isfinite(t):
        raise ValueError(f"particle source time={t!r} must be finite")
    return t


def _fire_anchors(source) -> list:
    """Where the source's fires are (world m, each a tuple): its params' fire emitters (two
    emitters at one place count once), at most MAX_FIRE_LIGHTS; for a source without
    emitters, the centre of its particles' box when any of its particles is fire (a
    ParticleSet); else none."""
    emitters = getattr(source.params, "emitter_list", None)
    anchors = []
    if emitters is not None:
        for e in emitters:
            if getattr(e, "material", "") == "fire":
                place = tuple(float(x) for x in e.position)
                if place not in anchors:
                    anchors.append(place)
        return anchors[:MAX_FIRE_LIGHTS]
    particles = getattr(source, "particles", None)
    if particles is not None and particles.dtype.names and "material" in particles.dtype.names:
        alive = particles["lifetime"] > 0
        fire = alive & (particles["material"] == MATERIALS.index("fire"))
        if fire.any():
            return [tuple(float(x) for x in particles["position"][fire].mean(axis=0))]
    return []


def _target_view(target) -> tuple[object, tuple[int, int], str]:
    """(view, (width, height), format) of a GPUTexture or GPUTextureView."""
    if isinstance(target, wgpu.GPUTexture):
        tex = target
        view = target.create_view()
    elif isinstance(target, wgpu.GPUTextureView):
        tex = target.texture
        view = target
    else:
        raise ValueError(
            f"target must be a GPUTexture or GPUTextureView, got {type(target).__name__}"
        )
    width, height = tex.size[0], tex.size[1]
    return view, (width, height), tex.format


class Renderer:
    """Draws a particle source and the scene.

    A particle source (a :class:`~pywgsmoke.sim.Simulation`, a :class:`.ParticleSet`) has
    ``device``, ``particle_buffer`` (``capacity`` records of ``PARTICLE_DTYPE``), ``capacity``,
    ``params`` (``lifetime`` s, ``smoothing_radius`` m, optionally ``particle_mass`` kg and
    ``rest_density`` kg/m^3) and ``world``, the :class:`~pywgsmoke.sim.World` whose box and
    spheres each frame draws where they are. Sprites are ``sprite_size`` h across; with a
    mass and a rest density each particle's opacity is scaled by its rest volume per sprite
    area (:func:`.frame.particle_opacity`), so the smoke looks the same at any
    SimParams.resolution.

    ``size``: (width, height) px of the image. ``scene``: :class:`pywgsmoke.scene.Scene`
    (default ``Scene.default()``). ``params``: :class:`RenderParams` (default settings).
    ``fast_encode``: record the render passes through pre-built C descriptors
    (:mod:`.fastpass`); False uses wgpu-py's public API only.
    """

    def __init__(self, device, size, scene=None, params: RenderParams | None = None, *,
                 fast_encode: bool = True):
        from .scene import Scene

        if params is None:
            params = RenderParams()
        if not isinstance(params, RenderParams):
            raise ValueError(f"params must be a RenderParams, got {type(params).__name__}")
        self.device = device
        self.params = params
        self.scene = (scene or Scene.default()).validated()
        self.graph = RenderGraph(device, check_size(device, size), params)
        self.frame = FrameState()
        # The ray casters' sphere count is a pipeline constant: start from the default world's,
        # the first frame's world sets it.
        self.world = World.default()
        spheres = len(self.world.spheres)
        self.sort = SortPass()
        self.shadow = ShadowMapPass(device, self.graph, spheres)
        self.volume = SmokeVolumePass(device, self.graph)
        self.fire = FireLightPass(device, self.graph)
        self.scene_depth = SceneDepthPass(device, self.graph, spheres)
        self.slices = SlicePass(device, self.graph, self.scene.light_color, fast=fast_encode,
                                octaves=params.scattering_octaves,
                                detail_octaves=params.detail_octaves,
                                fine_edge=fine_edge_on(params))
        self.scene_color = SceneColorPass(device, self.graph, spheres)
        self.inscatter = InScatterPass(device, self.graph, params.shaft_samples)
        self.shafts = SunShaftsPass(device, self.graph, params.shaft_samples)
        self.composite = CompositePass(device, self.graph, params.exposure, params.tone_map,
                                      params.tone_contrast, params.detail_octaves)
        #: One frame, in order.
        self.passes = (self.sort, self.shadow, self.volume, self.fire, self.scene_depth,
                       self.slices, self.scene_color, self.inscatter, self.shafts,
                       self.composite)
        check_order(self.passes)
        for full_screen in (self.shadow, self.scene_depth, self.scene_color, self.shafts,
                            self.inscatter, self.composite, self.slices.blur):
            full_screen.fast = fast_encode
        self._sorts: dict[int, HalfVectorSort] = {}
        self._scene_key = None
        self._frame_dirty = True
        # What the passes were last bound over: (graph generation, particle buffer, sort);
        # None binds them again next frame (a pipeline changed).
        self._bound = None
        self.last_front_to_back = True
        #: What render() shows: "final", or a diagnostic texture (composite.VIEWS).
        self.view = "final"

    @property
    def size(self) -> tuple[int, int]:
        return self.graph.size

    def matte(self) -> np.ndarray:
        """The smoke's coverage in the last frame (0 clear to 1 opaque) at the output size, as
        the composite drew it (brought up from the eye buffer, with the fine edge): H x W
        float32 (waits for the GPU)."""
        from .readback import read_texture

        return np.clip(read_texture(self.device, self.graph.hdr.texture)[..., 3], 0.0, 1.0)

    def resize(self, size) -> None:
        """New output size (width, height) px."""
        self.graph.resize(size)

    def set_scene(self, scene) -> None:
        """Change the scene (light, sky, colours); takes effect next frame. The box and the
        spheres are the particle source's (its ``world``), read each frame."""
        self.scene = scene.validated()
        if self.slices.set_light_color(self.scene.light_color):
            self._bound = None
        self._scene_key = None

    def _follow_world(self, world) -> None:
        """Draw the source's box and spheres where they are now."""
        if world == self.world:
            return
        if len(world.spheres) != len(self.world.spheres):  # a pipeline constant
            for ray_caster in (self.shadow, self.scene_depth, self.scene_color):
                ray_caster.set_spheres(len(world.spheres))
            self._bound = None
        self.world = world
        self._scene_key = None

    #: RenderParams fields that size the graph's textures (declared ``change="rebuild"``):
    #: changing one needs a new Renderer.
    SIZED = tuple(name for name, spec in specs(RenderParams).items() if spec.change == "rebuild")

    def set_params(self, params: RenderParams) -> bool:
        """Change the render parameters in place (a panel's slider: no textures made again, the
        shadow map kept unless the sprite size moved the light's frustum). Returns False, and
        changes nothing, when a field of ``SIZED`` differs: make a new Renderer for those."""
        if not isinstance(params, RenderParams):
            raise ValueError(f"params must be a RenderParams, got {type(params).__name__}")
        old = self.params
        if any(getattr(params, name) != getattr(old, name) for name in self.SIZED):
            return False
        self.params = self.graph.params = params
        if params.slices != old.slices:
            self._sorts.clear()
        if params.shaft_samples != old.shaft_samples:
            self.shafts.set_samples(params.shaft_samples)
            self.inscatter.set_steps(params.shaft_samples)
            self._bound = None
        variant = (params.scattering_octaves, params.detail_octaves, fine_edge_on(params))
        if variant != (self.slices.octaves, self.slices.detail_octaves, self.slices.fine_edge):
            self.slices.set_octaves(*variant)
            self.composite.set_detail_octaves(params.detail_octaves)
            self._bound = None
        if ((params.exposure, params.tone_map, params.tone_contrast)
                != (old.exposure, old.tone_map, old.tone_contrast)):
            self.composite.set_exposure(params.exposure, params.tone_map, params.tone_contrast)
        self._frame_dirty = True
        return True

    def invalidate_shadow_map(self) -> None:
        """Draw the shadow map again next frame (benchmarks time it this way)."""
        self.shadow.invalidate()

    def _sort_for(self, capacity: int) -> HalfVectorSort:
        sort = self._sorts.get(capacity)
        if sort is None:
            if len(self._sorts) > 4:
                self._sorts.clear()
            sort = HalfVectorSort(self.device, self.graph, capacity, self.params.slices)
            self._sorts[capacity] = sort
        return sort

    def _bind(self, frame: FrameInputs) -> None:
        """Bind every pass over the graph's current textures and this frame's buffers."""
        for p in self.passes:
            p.bind(frame)
        self._bound = (self.graph.generation, frame.particles, frame.sort)

    def encode(self, encoder, source, camera, target_view, target_format, timer=None) -> None:
        """Record one frame into ``encoder`` (the frame's uniforms are written at once)."""
        if self.view not in VIEWS:
            raise ValueError(f"Renderer.view={self.view!r}: one of {', '.join(VIEWS)}")
        capacity, lifetime, radius, self_density, opacity = _check_source(self.device, source)
        self._follow_world(source.world)
        # What the light's frustum (and so the shadow map) and the smoke volume's cells depend
        # on besides the scene and the world.
        params = self.params
        scene_key = (radius, params.sprite_size, params.sprite_growth)
        if scene_key != self._scene_key:
            self._scene_key = scene_key
            self._frame_dirty = True
            self.shadow.invalidate()
            self.graph.set_volume(volume_grid(self.world, params, radius)[2])
        if self._frame_dirty:
            self.frame.set_scene(self.scene, self.world, params, radius)
            self._frame_dirty = False
        self.frame.set_view(camera, self.graph.size, params.light_buffer_size,
                            self.graph.eye_size)
        self.frame.set_source(capacity, lifetime, self_density, opacity, _source_time(source))
        anchors = _fire_anchors(source) if params.fire_light > 0 and params.materials else []
        self.frame.set_fires(anchors, params.fire_light)
        self.fire.active = bool(anchors)
        self.last_front_to_back = self.frame.front_to_back
        self.device.queue.write_buffer(self.graph.uniforms, 0, self.frame.tobytes())

        frame = FrameInputs(source.particle_buffer, capacity, self._sort_for(max(capacity, 1)),
                            self.frame.front_to_back, params, self.view, target_view,
                            target_format)
        bound = self._bound
        if (bound is None or bound[0] != self.graph.generation
                or bound[1] is not frame.particles or bound[2] is not frame.sort):
            self._bind(frame)
        for p in self.passes:
            if p.wanted(frame):
                p.encode(encoder, frame, timer)

    def render(self, source, camera, target=None, timer=None):
        """Draw one frame of ``source`` seen by ``camera``.

        ``target``: a GPUTexture or GPUTextureView (a window's); the renderer follows its size.
        Without one the frame goes to the renderer's own texture and comes back as an
        H x W x 4 uint8 numpy array (sRGB, row 0 at the top).
        ``timer``: an optional :class:`pywgsmoke.gpu.FrameTimer` (benchmarks).
        """
        if target is None:
            view, fmt = self.graph.output.view, OUTPUT_FORMAT
        else:
            view, size, fmt = _target_view(target)
            self.resize(size)
        encoder = self.device.create_command_encoder(label="frame")
        self.encode(encoder, source, camera, view, fmt, timer)
        if timer is not None:
            timer.resolve(encoder)
        self.device.queue.submit([encoder.finish()])
        if target is None:
            return self.read_output()
        return None

    def read_output(self) -> np.ndarray:
        """The renderer's own output texture as H x W x 4 uint8 (waits for the GPU)."""
        width, height = self.graph.size
        tex = self.graph.output.texture
        raw = self.device.queue.read_texture(
            {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
            {"offset": 0, "bytes_per_row": 4 * width, "rows_per_image": height},
            (width, height, 1),
        )
        return np.frombuffer(raw, np.uint8).reshape(height, width, 4).copy()
