"""An example scene simulated to a moment, for the render tests that measure the examples."""

from __future__ import annotations

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def simulated(device, name: str, seconds: float):
    """(SceneConfig, Simulation) of ``examples/NAME.toml`` advanced ``seconds`` s."""
    from pywgsmoke import scenefile
    from pywgsmoke.sim import Simulation

    config = scenefile.load(EXAMPLES / f"{name}.toml")
    sim = Simulation(config.sim, device=device)
    sim.advance(seconds)
    return config, sim
