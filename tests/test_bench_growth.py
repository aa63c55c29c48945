"""bench growth: rows along the report's table, progress, the plot, and Ctrl-C keeping a plot."""

import os
import signal
import subprocess
import sys

import imageio.v3 as iio
import pytest

from pywgsmoke import gpu
from pywgsmoke.bench import growth


@pytest.mark.slow
def test_rows_follow_the_seed_and_time_steps_and_frames(device, tmp_path):
    calls = []
    rows = []
    result = growth.run(0.01, 0.005, device=device, until=30, render_size=(64, 36),
                        progress=lambda done, total, row: calls.append((row, done, total)),
                        report=rows.append)
    assert not result["interrupted"]
    assert [r["report_time_s"] for r in result["rows"]] == [10, 30] and rows == result["rows"]
    for row in result["rows"]:
        # The emission follows the report's table, in whole layers.
        assert abs(row["particles"] - row["report_particles"]) <= 0.01 * row["report_particles"]
        assert row["ms_per_step"] > 0
        assert row["ms_per_frame"] == pytest.approx(row["ms_per_step"] + row["render_ms"])
        assert row["report_ms_per_frame"] == pytest.approx(growth.BUDGET_MS)
    # Progress for each row, up to its last step.
    for index in (0, 1):
        mine = [c for c in calls if c[0] == index]
        assert mine and mine[-1][1] == mine[-1][2]

    pytest.importorskip("matplotlib")
    path = tmp_path / "growth.png"
    growth.plot(result, str(path))
    image = iio.imread(path)
    assert image.shape[0] > 400 and image.shape[1] > 600
    assert os.listdir(tmp_path) == ["growth.png"]  # no temporary file left


def test_default_stops_early_on_a_cpu_adapter(monkeypatch):
    monkeypatch.setattr(gpu, "device_adapter_info", lambda device: {"adapter_type": "CPU"})
    assert growth.default_until(None) == growth.CPU_UNTIL == 150
    assert [r[0] for r in growth.rows_until(150)] == [10, 30, 60, 90, 120, 150]
    monkeypatch.setattr(gpu, "device_adapter_info",
                        lambda device: {"adapter_type": "DiscreteGPU"})
    assert growth.default_until(None) == 300
    assert growth.rows_until(300) == growth.REPORT_TABLE


@pytest.mark.slow
def test_ctrl_c_keeps_a_plot_of_the_rows_done(device, tmp_path):
    # pyplot here first: a fresh matplotlib builds its font cache on its first import, which
    # must not count against the interrupted run's time to write its plot.
    pytest.importorskip("matplotlib.pyplot")
    plot = tmp_path / "growth.png"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pywgsmoke", "bench", "growth", "--time-scale", "0.02",
         "--until", "300", "--render-size", "0", "--plot", str(plot)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines = []
        for line in proc.stdout:
            lines.append(line)
            if line.split()[:1] == ["10"]:  # the first row is done
                break
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=300)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "growth: row 1/9 (seed 10 s, 2500 particles): step" in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("pywgsmoke: interrupted after ") and str(plot) in last, err
    assert iio.imread(plot).ndim == 3
    assert os.listdir(tmp_path) == ["growth.png"]
