# The package under test: PYTHONPATH (ctest sets it to <build>/python), else the default build
# folder beside the sources. The CLI the sweep is compared with: ROTORKIT_CLI, else build/bin.
import os
import pathlib
import sys

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ROTORKIT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
if not any((pathlib.Path(p) / "rotorkit" / "__init__.py").exists() for p in sys.path if p):
    sys.path.insert(0, str(SOURCE_DIR / "build" / "python"))


@pytest.fixture
def source_dir():
    return SOURCE_DIR


@pytest.fixture
def cli():
    return os.environ.get("ROTORKIT_CLI", str(SOURCE_DIR / "build" / "bin" / "rotorkit"))
