"""Settings from Python that once got misleading messages (issue 25, 11)."""
import pytest

import flotilla


@pytest.mark.parametrize("setting,value,message", [
    ("gamma", 1e16, "gamma = 1e+16 must be a finite number in [0, 1e+15]"),
    ("boundary_layer", 1e300, "boundary layer 1e+300 must be a finite number in [0, 1e+15]"),
    ("seed", 2**64, "setting 'seed' = 18446744073709551616 must be in 0 ... 2^53"),
    ("seed", 2**53 + 1, "setting 'seed' = 9007199254740993 must be in 0 ... 2^53"),
    ("threads", 2**63, "setting 'threads' = 9223372036854775808 must be in 1 ... 64"),
    ("threads", 0, "setting 'threads' = 0 must be in 1 ... 64"),
])
def test_bad_settings_are_value_errors_naming_the_setting_and_its_limit(paper, setting, value, message):
    scene = flotilla.Scene.load(paper)
    with pytest.raises(ValueError) as raised:
        scene.set(**{setting: value})
    assert message in str(raised.value)
    with pytest.raises(ValueError) as raised:
        scene.run(duration=0.1, **{setting: value})
    assert message in str(raised.value)


def test_a_scenes_law_library_needs_the_users_word(paper, tmp_path, law_libraries):
    import os
    text = open(paper).read().replace('<text name="flotilla/law" data="velocity"/>',
                                      '<text name="flotilla/law_library" data="%s"/><text name="flotilla/law" data="velocity"/>'
                                      % os.path.join(law_libraries, "libtest_no_laws.so"))
    scene = tmp_path / "scenes" / "library.xml"
    scene.parent.mkdir()
    os.symlink(os.path.join(os.path.dirname(os.path.dirname(paper)), "models"), tmp_path / "models")
    scene.write_text(text)
    with pytest.raises(Exception) as raised:
        flotilla.Scene.load(str(scene))
    assert "allow_scene_libraries=True" in str(raised.value)
    with pytest.raises(Exception) as raised:  # allowed: loaded, and refused for what it is
        flotilla.Scene.load(str(scene), allow_scene_libraries=True)
    assert "registers no laws" in str(raised.value)


@pytest.mark.parametrize("setting", ["duration", "gamma", "dt", "boundary_layer", "sample_period"])
def test_an_int_beyond_a_doubles_range_is_a_value_error(paper, setting):
    scene = flotilla.Scene.load(paper)
    with pytest.raises(ValueError) as raised:
        scene.set(**{setting: 10**400})
    assert f"setting '{setting}' = 1000" in str(raised.value) and "out of a double's range" in str(raised.value)
    with pytest.raises(ValueError) as raised:
        scene.run(gains={"k_P": 10**400})
    assert "setting 'gains['k_P']'" in str(raised.value)


def test_a_path_with_a_nul_is_refused_not_cut(paper, tmp_path):
    with pytest.raises(ValueError, match="Scene.load: the path holds a NUL character"):
        flotilla.Scene.load(paper + "\0.bak")
    result = flotilla.Scene.load(paper).run(duration=0.1)
    with pytest.raises(ValueError, match="to_csv: the path holds a NUL character"):
        result.to_csv(str(tmp_path / "x.csv") + "\0.bak")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="write_summary: the path holds a NUL character"):
        result.write_summary(str(tmp_path / "s.json") + "\0")
    with pytest.raises(ValueError, match="load_law_library: the path holds a NUL character"):
        flotilla.load_law_library("/tmp/x.so\0")
