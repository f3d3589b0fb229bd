"""Fixtures of the CLI tests."""

import pytest


@pytest.fixture
def storage_url(tmp_path):
    """A fresh SQLite store in the test's own folder."""
    return f"sqlite:///{tmp_path / 'store.db'}"
