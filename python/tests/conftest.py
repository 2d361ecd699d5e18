"""Shared fixtures: the module under test (from PYTHONPATH, set by ctest) and the CLI binary."""
import os
import shutil

import pytest


@pytest.fixture(scope="session")
def cli():
    """Path of the built `rotsync` CLI (ROTSYNC_CLI, set by ctest), else skip."""
    path = os.environ.get("ROTSYNC_CLI") or shutil.which("rotsync")
    if not path or not os.path.exists(path):
        pytest.skip("the rotsync CLI is not built (ROTSYNC_CLI unset)")
    return path
