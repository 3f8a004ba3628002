"""Shared fixtures of the Python tests (CTest python.*, tests/CMakeLists.txt): the source tree,
the CLI built next to the module, and one short run of the paper scenario."""
import os

import pytest

import cotrans

SOURCE_DIR = os.environ.get(
    "COTRANS_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(__file__))))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli():
    """The `cotrans` executable of the same build (COTRANS_CLI), or the test is skipped."""
    path = os.environ.get("COTRANS_CLI", "")
    if not path:
        pytest.skip("COTRANS_CLI is not set (CTest sets it)")
    assert os.access(path, os.X_OK), path
    return path


@pytest.fixture(scope="session")
def paper_run():
    """The paper scenario, decentralized, sqp-rti, 15 s of simulated time (about half a second
    of wall time): it converges at about 13 s."""
    return cotrans.run(cotrans.paper_scenario(), solver="sqp-rti", duration=15.0)
