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
