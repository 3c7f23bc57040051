"""A run's state: Result.state, Scene.run(resume=...), State.save / State.load."""
import numpy as np
import pytest

import flotilla

EVERYTHING = ('<numeric name="flotilla/control_rate" data="20"/>'
              '<numeric name="flotilla/sensor_noise" data="0.05 0.05 0.01 0.005 0.005"/>'
              '<numeric name="flotilla/links" data="0.1 0 0.2 0"/>'
              '<numeric name="flotilla/current" data="0.2 104"/>'
              '<numeric name="flotilla/current_variation" data="0.1 0.05 0 0.5 0.5"/>')


@pytest.fixture
def scene(source, tmp_path):
    import os
    text = open(os.path.join(source, "scenes", "paper_adaptive.xml")).read()
    anchor = '<numeric name="flotilla/v0" data="0.4 0.1"/>'
    assert anchor in text
    path = os.path.join(source, "scenes", ".resume_test_%d.xml" % os.getpid())
    with open(path, "w") as f:
        f.write(text.replace(anchor, anchor + EVERYTHING))
    yield flotilla.Scene.load(path)
    os.remove(path)


def test_a_run_resumed_from_its_state_goes_on_as_one_never_stopped(scene, tmp_path):
    whole = scene.run(duration=6)
    first = scene.run(duration=2.5)
    assert first.state.time == pytest.approx(2.5)
    rest = scene.run(resume=first.state, duration=6)
    assert rest.status == "completed"
    n = len(first.t)
    assert np.array_equal(np.concatenate([first.t, rest.t]), whole.t)
    for name in ("x", "y", "psi", "u", "v", "r", "F", "T", "error", "gamma"):
        a = np.concatenate([getattr(first, name), getattr(rest, name)])
        assert np.array_equal(a, getattr(whole, name), equal_nan=True), name
    # an extended run: the same sums and peaks; its settled window stays the first run's (from 1.25 s)
    for a, b in zip(rest.summary["agents"], whole.summary["agents"]):
        for key in ("final_error", "max_error", "iae", "ise", "effort", "peak_F", "peak_T", "step_peak_T", "gamma_max"):
            assert a.get(key) == b.get(key), key
    assert rest.summary["fleet"]["settling_time"] == 1.25 and whole.summary["fleet"]["settling_time"] == 3
    # resumed where it ended: nothing more to run, the same summary, whole
    again = scene.run(resume=whole.state)
    assert len(again.t) == 0
    assert again.summary == whole.summary
    # through a file, on another Scene object of the same file
    path = str(tmp_path / "state.bin")
    first.state.save(path)
    again = flotilla.Scene.load(scene.path).run(resume=flotilla.State.load(path), duration=6)
    assert np.array_equal(again.x, rest.x)
    assert n > 0


def test_what_resume_refuses(scene, paper, tmp_path):
    first = scene.run(duration=1)
    with pytest.raises(ValueError, match="only duration .* may be given, not law"):
        scene.run(resume=first.state, law="no-velocity")
    with pytest.raises(ValueError, match="resume: duration 0.5 s is before the checkpoint's t"):
        scene.run(resume=first.state, duration=0.5)
    with pytest.raises(TypeError, match="resume: a flotilla.State"):
        scene.run(resume="state.bin")
    with pytest.raises(RuntimeError, match="not that file as it was"):
        flotilla.Scene.load(paper).run(resume=first.state)
    bad = tmp_path / "bad.bin"
    bad.write_bytes(b"FLOTILLA CHECKPOINT\n" + b"\0" * 40)
    with pytest.raises(RuntimeError, match="bad.bin: "):
        flotilla.State.load(str(bad))


def test_a_diverged_run_has_no_state_and_a_loaded_state_names_its_file(paper, tmp_path):
    scene = flotilla.Scene.load(paper)
    diverged = scene.run(duration=1, gains={"gamma": 1e15})
    assert diverged.status == "diverged" and diverged.state is None
    path = str(tmp_path / "paper.bin")
    scene.run(duration=0.5).state.save(path)
    other = flotilla.Scene.load(paper.replace("paper_four_usv", "paper_adaptive"))
    with pytest.raises(RuntimeError, match="resume: .*paper.bin: the checkpoint's scene was"):
        other.run(resume=flotilla.State.load(path))
