"""The episode GIF: blitted frames show what a full redraw of each frame shows."""

import io

import numpy as np
import pytest

from wfmon.task.render import _Animation


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    from wfmon.app.simulate import simulate
    from wfmon.compose.config import load_config

    kept = {}

    def keep(frames, path, **kw):
        kept.update(frames=frames, kw=kw)

    out = tmp_path_factory.mktemp("simulate")
    raw, cfg = load_config(["controller=heuristic", "filter=pf", "time_limit_s=15", "seed=2", f"out_dir={out}"])
    simulate(raw, cfg, show_progress=False, gif_writer=keep)
    return kept["frames"], kept["kw"]


@pytest.mark.slow
def test_blitted_frames_are_the_full_redraws(frames):
    frames, kw = frames
    assert len(frames) == 7 and frames[0].belief is not None and frames[0].particle_wind is not None  # 4 panels
    blitted = list(_Animation.draw(frames[0], kw["extent_m"], kw["fuel_max"]).frames_rgba(frames, kw["dpi"]))
    redraw = _Animation.draw(frames[0], kw["extent_m"], kw["fuel_max"])
    for k, frame in enumerate(frames):
        redraw.update(frame)
        for _ in range(1 + (k == 0)):  # the layout settles in the first frame's redraws
            buf = io.BytesIO()
            redraw.fig.savefig(buf, format="rgba", dpi=kw["dpi"])
        full = np.frombuffer(buf.getbuffer(), np.uint8).reshape(blitted[k].shape)
        differ = (full != blitted[k]).any(axis=2)
        # Only antialiased pixels at the images' edges may differ, and only slightly.
        assert differ.mean() < 1e-3, (k, int(differ.sum()))
        assert np.abs(full.astype(int) - blitted[k])[differ].max(initial=0) < 40, k
        assert not np.array_equal(blitted[k], blitted[k - 1]) or k == 0  # each frame is drawn anew
