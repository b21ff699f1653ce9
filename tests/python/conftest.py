"""Where the tests find the command-line tool and the shared data (CI: .ci/run sets both)."""
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def hexo_cli() -> str:
    path = os.environ.get("HEXO_CLI", str(ROOT / "build" / "hexo"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"the hexo command-line tool is not at {path} (build it, or set HEXO_CLI)")
    return path


@pytest.fixture(scope="session")
def trial() -> pathlib.Path:
    """OpenSim's subject01 walking trial (../shared/data): missing, the tests that need it fail."""
    path = pathlib.Path(os.environ.get("HEXO_SHARED_DATA", str(ROOT.parent / "shared" / "data"))) / "opensim_gait10dof_subject01_walk"
    if not (path / "IK" / "subject01_walk_IK.mot").is_file():
        pytest.fail(f"the shared trial is missing: {path}")
    return path


@pytest.fixture(scope="session")
def models() -> pathlib.Path:
    return ROOT / "models"
