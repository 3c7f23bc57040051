"""Flotilla from Python: load scenes, run and compare them, and write formation laws.

    import flotilla
    scene = flotilla.Scene.load("scenes/paper_four_usv.xml")
    result = scene.run(law="no-velocity", duration=20)
    result.error[-1]          # each agent's tracking error at the end (numpy)
    result.summary["agents"]  # what summary.json holds

A law written in Python has the same contract as a C++ one (law_api.h); see Law.
"""
try:
    import numpy as _numpy  # noqa: F401 (the module's arrays; pybind11 would only import it at the first one)
    from ._flotilla import (LawContext, Observation, Result, Scene, State, __version__, compare, law_api_version, law_info,
                            law_names, load_law_library, register_law, settings)
except ImportError as error:  # another interpreter than the module's (pyenv, conda first on PATH), or no numpy
    import os as _os
    import sys as _sys
    _launcher = _os.path.join(_os.path.dirname(_os.path.dirname(_os.path.dirname(_os.path.abspath(__file__)))), "python3")
    raise ImportError(f"the flotilla module cannot load into {_sys.executable} (Python {_sys.version.split()[0]}): {error}. "
                      f"It was built for the Python that CMake found (Debian's python3 with python3-numpy); run "
                      f"{_launcher} instead of python3 (it is that Python, with the module on its path), or rebuild "
                      f"with -DPython3_EXECUTABLE=$(command -v python3) for this one and its numpy") from error

__all__ = ["Law", "LawContext", "Observation", "Result", "Scene", "State", "compare", "law_info", "law_names",
           "load_law_library", "register_law", "settings", "__version__", "law_api_version"]


class Law:
    """A follower's formation law, the Python form of flotilla::FollowerController.

    Register a subclass with flotilla.register_law(name, MyLaw, gains=[...], defaults=[...]);
    scenes and runs then select it by name like a built-in law. One instance is made per
    follower, with a LawContext: its agent index, its neighbours (the rows of the observation's
    arrays), its gains by name, the hull its controller assumes, the boundary layer, and the
    local gradient F_i (context.gradient(x) or context.gradient_matrix).

    compute(obs, state) returns (F, T, state_derivative): the surge force, the yaw moment and
    d/dt of the law's own state (state_size numbers; the engine integrates them with the plant).
    It must not keep state of its own between calls: RK4 evaluates it at trial states.
    """

    state_size = 0
    needs_relative_velocity = False

    def __init__(self, context):
        self.context = context

    def initial_state(self, start):
        """The state at t = 0; start holds the scene's theta0, upsilon0 and eta0 for this vessel."""
        return [0.0] * self.state_size

    def compute(self, obs, state):
        raise NotImplementedError("a Law must define compute(obs, state)")
