import os

# With the suite spread over the cores (pytest-xdist, `-n auto`) each worker computes on its
# own core: torch's (OpenMP's) threads, one per core by default in every worker, would make
# the workers take turns on the same cores. Read by torch when it is first imported, below.
if int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) > 1:
    os.environ.setdefault("OMP_NUM_THREADS", "1")

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

# Reproducible in CI, a fresh random search on a developer's machine.
settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=300, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", deadline=None, max_examples=300, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("deep", deadline=None, max_examples=5000, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture(autouse=True, scope="session")
def _sb3_logs_in_a_temp_folder(tmp_path_factory):
    """stable-baselines3 makes a log folder for every learn() call, under the system's temp
    folder unless SB3_LOGDIR names one: the session's go into one of pytest's."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("SB3_LOGDIR", str(tmp_path_factory.mktemp("sb3")))
        yield
