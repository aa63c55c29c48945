"""FullscreenPass: the base of the passes that draw one full-screen triangle (the shadow map,
the opaque scene, the sun shafts, the composite and tone map).

A pass names its ``SHADER`` (whose vertex stage ``vs_main`` makes the triangle from three
vertex indices), makes its pipelines with :meth:`pipeline`, makes its bind groups and pass
descriptors in :meth:`_rebind` (called again whenever the graph remakes its textures, after a
resize), and records with :meth:`draw`.
"""

from __future__ import annotations

from .. import gpu
from . import fastpass


class FullscreenPass:
    SHADER: str = ""

    def __init__(self, device, graph):
        self.device = device
        self.graph = graph
        self.module = gpu.shader_module(device, self.SHADER)
        self._generation = -1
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

    def bind(self, pipeline, resources: dict):
        return gpu.bind_group(self.device, pipeline, resources)

    def _rebind(self) -> None:
        """Bind groups and pass descriptors over the graph's current textures."""

    def refresh(self) -> None:
        """Rebind when the graph's textures were made again since the last time."""
        if self._generation != self.graph.generation:
            self._rebind()
            self._generation = self.graph.generation

    def invalidate(self) -> None:
        """Rebind before the next draw (a pipeline changed)."""
        self._generation = -1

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
