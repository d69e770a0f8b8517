import pytest


@pytest.fixture(autouse=True)
def _no_can_leaks(can_leak_check):
    yield
