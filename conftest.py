"""
Settings of the whole pytest run (tests/ and every package's test/ folder).

- Child processes of the test process start from a fork server, not by forking it: by the
  time the ament_flake8 tests run, the test process holds DDS and executor threads, and a
  forked child (flake8's checker pool) can inherit a lock held by one of them and crash or hang.
- Under CI (``CI`` set), hypothesis draws the same examples every run (profile ``ci``), so a
  CI verdict is reproducible; elsewhere each run explores new examples (and keeps the
  failing ones in ``.hypothesis/``).
- Tests marked ``sweep`` (minutes each: every gait in a physics engine, a hundred goals) run
  on demand only: ``GAIT_SWEEPS=1 ./scripts/test -m sweep``; the default run skips them and
  keeps a small representative subset of each in ordinary tests.
"""

import multiprocessing
import os

from hypothesis import settings
import pytest

multiprocessing.set_start_method('forkserver', force=True)

settings.register_profile('ci', derandomize=True, database=None)
if os.environ.get('CI'):
    settings.load_profile('ci')


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Skip the on-demand sweeps unless GAIT_SWEEPS is set."""
    if os.environ.get('GAIT_SWEEPS'):
        return
    skip = pytest.mark.skip(reason='on-demand sweep: GAIT_SWEEPS=1 ./scripts/test -m sweep')
    for item in items:
        if 'sweep' in item.keywords:
            item.add_marker(skip)
