"""FullscreenPass: the base of the passes that draw one full-screen triangle (the shadow map,
the opaque scene, the in-scattering, the sun shafts, the light blur, the composite and tone
map).

A pass names its ``SHADER`` (which includes ``render/fullscreen.wgsl``, the triangle's vertex
stage ``vs_main``) and, in ``VARIABLES``, the WGSL variables each of its fragment stages binds
(:mod:`.bindings` gives their numbers). It makes its pipelines with :meth:`pipeline`, its bind
groups and pass descriptors in :meth:`bind` (called by the Renderer whenever the graph's
textures or the pass's pipelines were made again), and records with :meth:`draw`.
"""

from __future__ import annotations

from .. import gpu
from . import bindings, fastpass
from .graph import DEPTH_FORMAT
from .passes import RenderPass


class FullscreenPass(RenderPass):
    SHADER: str = ""
    #: fragment entry point -> the WGSL variables its pipeline binds
    VARIABLES: dict[str, tuple[str, ...]] = {}

    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        self.module = gpu.shader_module(device, self.SHADER)
        self._fast: dict[int, tuple] = {}  # id(desc) -> (desc, FastPass)
        #: Record through :mod:`.fastpass` (Renderer(fast_encode=False) turns it off).
        self.fast = True

    def pipeline(self, fragment: str, targets: list, depth: dict | None = None,
                 constants: dict | None = None, label: str = ""):
        """The render pipeline of fragment stage ``fragment`` over the full-screen triangle
        (cached: a new Renderer reuses the last one's)."""
        frag = {"module": self.module, "entry_point": fragment, "targets": targets}
        if constants:
            frag["constants"] = constants
        key = (self.SHADER, fragment, repr(targets), repr(depth),
               repr(sorted((constants or {}).items())))
        return gpu.render_pipeline(
            self.device, key, label=label or fragment, layout="auto",
            vertex={"module": self.module, "entry_point": "vs_main", "buffers": []},
            primitive={"topology": "triangle-list", "cull_mode": "none"},
            depth_stencil=depth, multisample={"count": 1}, fragment=frag)

    def bind_group(self, pipeline, fragment: str, given: dict | None = None):
        """The bind group of ``pipeline`` (of fragment stage ``fragment``) over the graph's
        resources by name; ``given``: resources the pass supplies itself."""
        return bindings.bind_group(self.device, pipeline, self.SHADER,
                                   self.VARIABLES[fragment], self.graph, given)

    def draw(self, encoder, timer, name: str, desc: dict, pipeline, group) -> None:
        """One render pass ``desc`` drawing the triangle with ``pipeline`` and ``group``,
        timed under ``name`` when ``timer`` is given. Untimed, a descriptor drawn before is
        recorded through :mod:`.fastpass` (its C struct made once)."""
        if self.fast and timer is None and fastpass.available():
            hit = self._fast.get(id(desc))
            if hit is None or hit[0] is not desc:
                if len(self._fast) > 16:
                    self._fast.clear()
                hit = (desc, fastpass.FastPass(encoder, desc))
                self._fast[id(desc)] = hit
            hit[1].draw(encoder, pipeline, group, 3)
            return
        rp = gpu.begin_render_pass(encoder, timer, name, desc)
        rp.set_pipeline(pipeline)
        rp.set_bind_group(0, group)
        rp.draw(3)
        rp.end()


class RayCastPass(FullscreenPass):
    """A full-screen pass casting rays into the opaque scene (``render/trace.wgsl``): the shadow
    map, the scene's depth, its colour. The scene's sphere count is a pipeline constant of the
    ray caster, so :meth:`set_spheres` makes the pipeline again.

    A subclass names its one fragment stage ``FRAGMENT``, its colour ``TARGETS`` and ``DEPTH``
    state, and the pass descriptor over its graph texture (:meth:`descriptor`); it writes
    ``writes[0]``, which also names its timer pass.
    """

    FRAGMENT: str = ""
    TARGETS: tuple = ()
    DEPTH: dict | None = None

    def __init__(self, device, graph, spheres: int = 0):
        super().__init__(device, graph)
        self.set_spheres(spheres)

    def set_spheres(self, spheres: int) -> None:
        """The scene's sphere count (at most MAX_SPHERES)."""
        self.ray_pipeline = self.pipeline(self.FRAGMENT, list(self.TARGETS), self.DEPTH,
                                          constants={"SCENE_SPHERES": spheres})

    def descriptor(self) -> dict:
        raise NotImplementedError

    def bind(self, frame) -> None:
        self.group = self.bind_group(self.ray_pipeline, self.FRAGMENT)
        self.desc = self.descriptor()

    def encode(self, encoder, frame, timer=None) -> None:
        self.draw(encoder, timer, self.writes[0], self.desc, self.ray_pipeline, self.group)


#: Depth state of a pass that writes every fragment's depth as the ray cast found it.
DEPTH_WRITE = {"format": DEPTH_FORMAT, "depth_write_enabled": True, "depth_compare": "always"}


def color_pass(label: str, target) -> dict:
    """A render pass descriptor clearing the graph texture ``target`` (a Target) to opaque
    black and drawing into it."""
    return {"label": label, "color_attachments": [{
        "view": target.view, "load_op": "clear", "store_op": "store",
        "clear_value": (0.0, 0.0, 0.0, 1.0),
    }]}


def depth_pass(label: str, target) -> dict:
    """A render pass descriptor clearing the depth texture ``target`` to 1 and writing it."""
    return {
        "label": label,
        "color_attachments": [],
        "depth_stencil_attachment": {
            "view": target.view, "depth_clear_value": 1.0, "depth_load_op": "clear",
            "depth_store_op": "store",
        },
    }
