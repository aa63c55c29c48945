"""Fixed render states for the reference images, and the image comparison.

Shared by ``tests/test_render_reference.py`` and ``tools/update_references.py`` so both draw
exactly the same frames. References are PNGs in ``tests/reference/``, taken on lavapipe.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pywgsmoke.render.camera import OrbitCamera
from pywgsmoke.render.params import RenderParams
from pywgsmoke.render.particles import ParticleSet
from pywgsmoke.render.scene import Scene
from pywgsmoke.sim.params import SimParams
from pywgsmoke.sim.world import World

SIZE = (256, 144)
REFERENCE_DIR = Path(__file__).resolve().parent / "reference"

#: Comparison: a pixel differs when any channel is off by more than ATOL (of 255); a
#: comparison fails when more than MAX_FRACTION of the pixels differ.
ATOL = 3
MAX_FRACTION = 0.002


@dataclass
class RenderState:
    name: str
    scene: Scene
    params: RenderParams
    camera: OrbitCamera
    source: str  # "plume", "report_plume", "cloud", "floor_cloud" or "empty"
    world: World = dataclasses.field(default_factory=World.default)  # the box and spheres

    def make_source(self, device) -> ParticleSet:
        if self.source == "plume":  # the default scene's plume, about
            return ParticleSet.column(device, 4000, (0.0, 0.1, 0.0), 0.25, 2.2, seed=7,
                                      lifetime=16.0)
        if self.source == "report_plume":  # the report's, in its 1.2 x 1.5 x 1.2 m box
            return ParticleSet.column(device, 3000, (0.0, 0.1, 0.0), 0.12, 1.1, seed=7)
        if self.source == "cloud":
            return ParticleSet.cloud(device, 2000, (0.1, 0.9, 0.0), 0.18, seed=3)
        if self.source == "floor_cloud":
            # Dense smoke lying across the floor and around a sphere: where soft particles
            # must show no step.
            return ParticleSet.cloud(device, 2500, (0.0, 0.05, 0.0), 0.3, seed=5)
        return ParticleSet(device, np.zeros((0, 3)), capacity=64)


#: The report's default camera (the default camera's framing may change with the scene).
REPORT_CAMERA = dict(target=(0.0, 0.6, 0.0), distance=3.2, yaw=30.0, pitch=15.0)


def states() -> dict[str, RenderState]:
    """The reference frames by name: the default look, and the report's look (every technique
    off, the report's scene) of two of the same shots."""
    default = Scene.default()
    high_sun = default.replace(light_direction=(0.35, 1.0, 0.2))
    low_sphere = World.default().replace(spheres=(((0.1, 0.12, 0.05), 0.12),))
    report_box = World.of(SimParams.report_model())
    toward_sun = OrbitCamera(yaw=245.0, pitch=-4.0, target=(0.0, 0.9, 0.0), distance=3.2)
    return {
        s.name: s
        for s in (
            RenderState("plume_default", default, RenderParams(), OrbitCamera(), "plume"),
            RenderState(
                "plume_front_lit", default, RenderParams(slices=32),
                OrbitCamera(yaw=255.0, pitch=10.0, distance=5.0, target=(0.0, 1.2, 0.0)),
                "plume",
            ),
            RenderState(
                "cloud_high_sun", high_sun, RenderParams(slices=32),
                OrbitCamera(pitch=35.0, distance=3.0), "cloud",
            ),
            RenderState(
                "floor_cloud", default, RenderParams(slices=32),
                OrbitCamera(pitch=25.0, distance=2.4, target=(0.0, 0.2, 0.0)), "floor_cloud",
                low_sphere,
            ),
            RenderState("empty_scene", default, RenderParams(slices=8), OrbitCamera(), "empty"),
            RenderState(
                "report_plume_default", Scene.report(), RenderParams.report_look(slices=24),
                OrbitCamera(**REPORT_CAMERA), "report_plume", report_box,
            ),
            RenderState(
                "report_plume_toward_sun", Scene.report(), RenderParams.report_look(slices=16),
                toward_sun, "report_plume", report_box,
            ),
        )
    }


def render_state(device, state: RenderState) -> np.ndarray:
    """The H x W x 4 uint8 image of a state."""
    from pywgsmoke.render.renderer import Renderer

    renderer = Renderer(device, SIZE, state.scene, state.params)
    source = state.make_source(device)
    source.world = state.world
    return renderer.render(source, state.camera)


def compare_images(actual: np.ndarray, expected: np.ndarray, atol: int = ATOL,
                   max_fraction: float = MAX_FRACTION) -> tuple[bool, float, np.ndarray]:
    """(ok, fraction of differing pixels, diff image). The diff image shows the expected image
    dimmed, with differing pixels in red scaled by their error (H x W x 3 uint8)."""
    if actual.shape != expected.shape:
        return False, 1.0, np.zeros((*expected.shape[:2], 3), np.uint8)
    err = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).max(axis=2)
    bad = err > atol
    fraction = float(bad.mean())
    diff = (expected[..., :3] // 3).astype(np.uint8)
    diff[bad] = np.stack([np.clip(128 + err[bad] * 4, 0, 255),
                          np.zeros(bad.sum()), np.zeros(bad.sum())], 1).astype(np.uint8)
    return fraction <= max_fraction, fraction, diff


def is_lavapipe(device) -> bool:
    from pywgsmoke import gpu

    info = gpu.device_adapter_info(device)
    text = " ".join(str(info.get(k, "")) for k in ("device", "description", "vendor")).lower()
    if not text.strip():
        text = gpu.describe_adapter(gpu.choose_adapter()).lower()
    return "llvmpipe" in text
