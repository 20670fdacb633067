import os
import pathlib
import shutil

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """The `footstepnet` CLI binary (FOOTSTEPNET_CLI, else the repository's target/)."""
    cand = [os.environ.get("FOOTSTEPNET_CLI")]
    cand += [str(REPO / "target" / p / "footstepnet") for p in ("debug", "release")]
    cand.append(shutil.which("footstepnet"))
    for c in cand:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    pytest.fail("no footstepnet CLI binary: run `cargo build` first or set FOOTSTEPNET_CLI")


@pytest.fixture(scope="session")
def parity_episodes():
    import json

    path = REPO / "tests" / "data" / "reference-transitions.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
