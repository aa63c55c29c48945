"""What a render pass is: the resources it reads and writes, by name, and one way to record it.

A pass names the graph textures (and the frame's buffers) it ``reads`` and ``writes``; the
Renderer calls :meth:`RenderPass.bind` when those were made again (a resize, a new particle
buffer or sort, a pipeline changed) and :meth:`RenderPass.encode` every frame the pass is
:meth:`RenderPass.wanted`. :func:`check_order` holds a list of passes to what it reads being
made before, and :func:`data_flow` writes the list as the table docs/design.md shows.
"""

from __future__ import annotations

from dataclasses import dataclass

from .graph import MADE_BY_GRAPH

#: What the frame brings from outside the graph: the particle source's buffer.
FRAME_INPUTS = ("particles",)


@dataclass(slots=True)
class FrameInputs:
    """What one frame's passes are recorded from, besides the graph.

    ``particles``: the source's particle buffer of ``capacity`` records; ``sort``: the
    HalfVectorSort of that capacity; ``front_to_back``: the eye pass's drawing order;
    ``params``: the RenderParams; ``view``: Renderer.view; ``target_view``,
    ``target_format``: where the frame goes.
    """

    particles: object
    capacity: int
    sort: object
    front_to_back: bool
    params: object
    view: str
    target_view: object
    target_format: str


class RenderPass:
    """One step of the frame. ``reads`` and ``writes``: graph texture names and the frame's
    buffers; a pass that reads what it writes itself clears it first. ``when``: in words, when
    :meth:`wanted` is true ("" for every frame)."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    when: str = ""

    def wanted(self, frame: FrameInputs) -> bool:
        return True

    def bind(self, frame: FrameInputs) -> None:
        """Make the bind groups and pass descriptors over the graph's current resources."""

    def encode(self, encoder, frame: FrameInputs, timer=None) -> None:
        raise NotImplementedError


def check_order(passes) -> None:
    """ValueError when a pass reads something that neither the graph, the frame's inputs, an
    earlier pass nor the pass itself makes."""
    made = set(MADE_BY_GRAPH) | set(FRAME_INPUTS)
    for p in passes:
        missing = set(p.reads) - made - set(p.writes)
        if missing:
            raise ValueError(f"{type(p).__name__} reads {', '.join(sorted(missing))} before any "
                             "pass writes it")
        made |= set(p.writes)


def data_flow(passes) -> str:
    """The passes as a markdown table: pass, reads, writes, when."""
    rows = ["| pass | reads | writes | when |", "| --- | --- | --- | --- |"]
    for p in passes:
        reads = ", ".join(f"`{name}`" for name in p.reads) or "-"
        writes = ", ".join(f"`{name}`" for name in p.writes)
        rows.append(f"| `{type(p).__name__}` | {reads} | {writes} | {p.when or 'every frame'} |")
    return "\n".join(rows) + "\n"
