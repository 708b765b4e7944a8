"""Read-back only when asked: `Pipeline.render(read="sync" | "none" | "async")` and `read_output`."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest


@pytest.fixture(scope="module")
def pipe(gl, built):
    from enigma_runtime.pipeline import Pipeline

    manifest, root = built("shadows")  # the same image every frame, another at night
    p = Pipeline.from_manifest(manifest, root, gl, (40, 24))
    yield p
    p.release()


@pytest.mark.gl
def test_the_three_read_modes_give_the_same_image(pipe, scene, monkeypatch):
    import enigma_runtime.pipeline as pipeline_module

    first = pipe.render(scene)
    assert isinstance(first, np.ndarray) and first.shape == (24, 40, 4)
    reads = []
    original = pipeline_module.read_rgba8
    monkeypatch.setattr(pipeline_module, "read_rgba8", lambda tex: reads.append(tex) or original(tex))
    assert pipe.render(scene, read="none") is None
    assert reads == []  # nothing came back from the GPU
    assert np.array_equal(pipe.read_output(), first)
    pending = pipe.render(scene, read="async")
    assert reads == [pipe.output.texture]  # only read_output read synchronously
    assert np.array_equal(pending.result(), first)
    assert pending.result() is pending.result()


@pytest.mark.gl
def test_a_pending_image_is_not_overwritten_by_later_frames(pipe, scene):
    night = dataclasses.replace(scene, time_ticks=18000)
    day_image = pipe.render(scene)
    night_image = pipe.render(night)
    assert not np.array_equal(day_image, night_image)  # the two frames really differ
    pending = pipe.render(scene, read="async")
    assert np.array_equal(pipe.render(night), night_image)
    assert np.array_equal(pending.result(), day_image)


@pytest.mark.gl
def test_unknown_read_mode_is_refused(pipe, scene):
    with pytest.raises(ValueError, match="read must be one of"):
        pipe.render(scene, read="later")
