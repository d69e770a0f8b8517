import pytest


@pytest.fixture(autouse=True)
def _no_can_leaks(can_leak_check):
    yield


from hilbench.paths import DEFAULT_CONFIG  # noqa: E402
from hilbench.runtime.bench import load_bench  # noqa: E402
from hilbench.runtime.session import RunSpec  # noqa: E402


@pytest.fixture(scope="session")
def bench():
    return load_bench(DEFAULT_CONFIG)


def service(t_init=0.2, decel=1.0, blended=1.0):
    def command(t):
        return (1.0, decel, blended) if t >= t_init - 1e-9 else (0.0, 0.0, blended)

    return command


@pytest.fixture
def short_spec():
    """A 12.5 m/s blended service stop, cut at ``time_limit_s`` (fault tests need only ~1 s)."""

    def make(time_limit_s=1.2, **kw):
        return RunSpec(
            name="short",
            initial_speed_m_s=12.5,
            brake_initiation_time_s=0.2,
            time_limit_s=time_limit_s,
            command=service(),
            **kw,
        )

    return make
