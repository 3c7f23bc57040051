"""Which Python the module is for (issue 25, 12): the README's lines failed with "No module named
'numpy'" where another python3 (pyenv, conda) comes first on PATH."""
import os
import subprocess
import sys


def test_the_launcher_runs_the_modules_python_whatever_comes_first_on_path(tmp_path):
    launcher = os.environ["FLOTILLA_PYTHON_LAUNCHER"]
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "python3").write_text("#!/bin/sh\necho 'the wrong python3' >&2\nexit 7\n")
    (fake / "python3").chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PATH"] = f"{fake}:{env['PATH']}"
    r = subprocess.run([launcher, "-c", "import flotilla, sys; print(flotilla.__version__, sys.executable)"],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    assert flotilla_version() in r.stdout
    assert os.path.realpath(r.stdout.split()[1]) == os.path.realpath(sys.executable)


def test_another_python_without_numpy_is_told_what_to_run(tmp_path):
    # a python whose numpy is missing: a numpy that cannot be imported, first on its path
    (tmp_path / "numpy").mkdir()
    (tmp_path / "numpy" / "__init__.py").write_text("raise ModuleNotFoundError(\"No module named 'numpy'\")\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = f"{tmp_path}:{env['PYTHONPATH']}"
    r = subprocess.run([sys.executable, "-c", "import flotilla"], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode != 0
    assert "the flotilla module cannot load into" in r.stderr, r.stderr
    assert "No module named 'numpy'" in r.stderr, r.stderr
    assert os.environ["FLOTILLA_PYTHON_LAUNCHER"] in r.stderr, r.stderr


def flotilla_version():
    import flotilla
    return flotilla.__version__
