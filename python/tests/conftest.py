import os
import sys

import pytest

SOURCE = os.environ.get("FLOTILLA_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
sys.path.insert(0, os.path.join(SOURCE, "examples", "python"))


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def paper():
    return os.path.join(SOURCE, "scenes", "paper_four_usv.xml")


@pytest.fixture
def binary():
    return os.environ["FLOTILLA_BINARY"]


@pytest.fixture
def law_libraries():
    return os.environ["FLOTILLA_LAW_LIBRARIES"]
