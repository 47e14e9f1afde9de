"""
Settings of the whole pytest run (tests/ and every package's test/ folder).

- Child processes of the test process start from a fork server, not by forking it: by the
  time the ament_flake8 tests run, the test process holds DDS and executor threads, and a
  forked child (flake8's checker pool) can inherit a lock held by one of them and crash or hang.
- Under CI (``CI`` set), hypothesis draws the same examples every run (profile ``ci``), so a
  CI verdict is reproducible; elsewhere each run explores new examples (and keeps the
  failing ones in ``.hypothesis/``).
"""

import multiprocessing
import os

from hypothesis import settings

multiprocessing.set_start_method('forkserver', force=True)

settings.register_profile('ci', derandomize=True, database=None)
if os.environ.get('CI'):
    settings.load_profile('ci')
