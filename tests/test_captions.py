"""Caption blocks under the figures (analyses.common.add_caption_block) and pluralisation."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
from matplotlib.figure import Figure

from shiftmass.analyses.common import add_caption_block, plural, wrap_caption


def _plot(path):
    figure = Figure(figsize=(4.0, 3.0))
    axes = figure.subplots()
    axes.plot([0, 1], [0, 1])
    figure.savefig(path, dpi=150)


def test_caption_block_keeps_the_plot_pixels_and_adds_the_text(tmp_path):
    path = tmp_path / "plot.png"
    _plot(path)
    before = mpimg.imread(path)
    caption = "What was run: a line.\nOpen choices: none. " + "long words " * 40
    add_caption_block(path, caption)
    after = mpimg.imread(path)
    lines = wrap_caption(caption, width=max(60, int(before.shape[1] / 9.0)))
    assert len(lines) >= 3
    assert after.shape[1] == before.shape[1] and after.shape[0] > before.shape[0] + 15 * len(lines)
    np.testing.assert_array_equal(after[: before.shape[0], :, :3], before[:, :, :3])
    block = after[before.shape[0]:, :, :3]
    assert np.count_nonzero(block.min(axis=-1) < 0.5) > 200  # dark text pixels were drawn under the plot


def test_plural():
    assert plural(1, "orbit") == "1 orbit" and plural(1.0, "sample") == "1 sample"
    assert plural(4, "orbit") == "4 orbits" and plural(0.5, "orbit") == "0.5 orbits"
