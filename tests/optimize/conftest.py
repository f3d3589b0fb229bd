import pytest

from pawjump.optimize import default_space
from pawjump.optimize.synthetic import Bowl


@pytest.fixture
def space():
    return default_space()


@pytest.fixture
def bowl(space):
    return Bowl.in_space(space)


@pytest.fixture
def storage_url(tmp_path):
    return f"sqlite:///{tmp_path / 'store.db'}"
