"""Scenes from Python: loading, settings by name, check() as `check --json`, compare()."""
import json
import subprocess

import pytest

import flotilla


def test_a_scene_loads_with_its_settings(paper):
    scene = flotilla.Scene.load(paper)
    assert scene.path == paper
    assert scene.agents == ["usv1", "usv2", "usv3", "usv4"]
    assert scene.roles == ["leader", "leader", "follower", "follower"]
    assert scene.law == "velocity"
    assert scene.gains == {"k": 3.0, "k_P": 1.5, "k_I": 0.15, "gamma": 2.0}
    assert scene.duration == 40 and scene.dt == 0.001 and scene.disturbances and scene.engine == "vessels"


def test_settings_change_by_name_and_are_checked_at_once(paper):
    scene = flotilla.Scene.load(paper)
    scene.law = "no-velocity"
    assert scene.gains == {"k1": 0.5, "k2": 5.0, "k3": 5.0, "gamma": 5.0}
    scene.gains = {"k2": 4}
    assert scene.gains["k2"] == 4 and scene.gains["k1"] == 0.5
    scene.set(duration=3, dt=0.002, threads=2, engine="single", disturbances=False, gamma=1.5, seed=7)
    assert scene.settings["duration"] == 3 and scene.settings["gains"]["gamma"] == 1.5
    with pytest.raises(ValueError, match="gain 'zz': law 'no-velocity' has the gains k1, k2, k3, gamma"):
        scene.gains = {"zz": 1}
    with pytest.raises(ValueError, match="k1 = -1 must be > 0"):
        scene.gains = {"k1": -1}
    with pytest.raises(ValueError, match="'nonsense' is not a registered law"):
        scene.law = "nonsense"
    with pytest.raises(ValueError, match="engine must be"):
        scene.engine = "fast"
    with pytest.raises(ValueError):
        scene.dt = -1
    with pytest.raises(TypeError, match="unknown setting 'durations'"):
        scene.run(durations=1)
    assert scene.law == "no-velocity" and scene.gains["k1"] == 0.5  # a refused change leaves the settings as they were


def test_a_bad_scene_names_the_file(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><custom><text name='flotilla/law' data='velocity'/></custom></mujoco>")
    with pytest.raises(Exception, match="bad.xml"):
        flotilla.Scene.load(str(bad))


def test_check_is_what_check_json_prints(paper, binary):
    cli = json.loads(subprocess.run([binary, "check", paper, "--json"], check=True, capture_output=True, text=True).stdout)
    assert flotilla.Scene.load(paper).check() == cli


def test_compare_is_what_compare_json_prints(paper, binary):
    out = subprocess.run([binary, "compare", paper, "--json", "--duration", "2", "--law", "velocity"],
                         capture_output=True, text=True)
    cli = json.loads(out.stdout)
    mine = flotilla.compare(flotilla.Scene.load(paper), duration=2, law="velocity")
    assert mine == cli
    assert mine["max_deviation_m"] < 1e-4 and mine["pass"]


def test_settings_of_the_wrong_type_name_the_setting(paper):
    scene = flotilla.Scene.load(paper)
    for key, value, message in [("duration", "abc", "setting 'duration' must be a number, got 'abc'"),
                                ("seed", 1.5, "setting 'seed' must be an int, got 1.5"),
                                ("threads", 1.0, "setting 'threads' must be an int"),
                                ("engine", 1, "setting 'engine' must be 'vessels' or 'single', got 1"),
                                ("disturbances", 0, "setting 'disturbances' must be True or False"),
                                ("dt", True, "setting 'dt' must be a number, got True"),
                                ("gains", {"k": "x"}, r"setting 'gains\['k'\]' must be a number"),
                                ("gains", [1], "setting 'gains' must be a dict")]:
        with pytest.raises(TypeError, match=message):
            scene.set(**{key: value})
    with pytest.raises(TypeError, match="setting 'duration' must be a number"):
        flotilla.compare(scene, duration="x")
    for key, value in [("gamma", float("inf")), ("boundary_layer", float("inf")), ("duration", float("nan")),
                       ("gamma", -1)]:
        with pytest.raises(ValueError, match="finite|must be"):
            scene.set(**{key: value})


def test_gains_given_to_run_add_to_the_scenes(paper):
    scene = flotilla.Scene.load(paper)
    scene.gains = {"k": 4}
    result = scene.run(gains={"k_P": 2}, duration=0.1)
    assert result.summary["gains"] == {"k": 4.0, "k_P": 2.0, "k_I": 0.15, "gamma": 2.0}
    with pytest.raises(ValueError, match="gamma is given twice"):
        scene.run(gamma=1, gains={"gamma": 2}, duration=0.1)


def test_check_runs_only_the_laws_the_scene_gives_and_its_own(paper):
    class Raising(flotilla.Law):
        def compute(self, obs, state):
            raise RuntimeError("must not run")

    flotilla.register_law("raising-unused", Raising)
    assert flotilla.Scene.load(paper).check()["law"] == "velocity"
    with pytest.raises(RuntimeError, match="must not run"):
        flotilla.Scene.load(paper).run(law="raising-unused", duration=0.1)


def test_a_run_too_large_to_keep_is_refused_before_it_starts(paper):
    with pytest.raises(ValueError, match="raise sample_period or shorten duration"):
        flotilla.Scene.load(paper).run(duration=1e7, dt=0.01, sample_period=0.01)


def test_the_settings_are_the_schemas(paper, binary):
    import json
    import subprocess
    listed = json.loads(subprocess.run([binary, "settings", "--json"], check=True, capture_output=True, text=True).stdout)
    assert flotilla.settings() == listed
    scene = flotilla.Scene.load(paper)
    names = [s["name"] for s in listed]
    for name in names:
        getattr(scene, name)  # every setting is an attribute
    assert set(scene.run(duration=0.01).summary) >= {"law", "gains", "duration", "dt", "seed", "engine", "threads"}
    with pytest.raises(TypeError, match="unknown setting 'x' \\(" + ", ".join(names) + "\\)"):
        scene.set(x=1)
