"""
Settings of the whole pytest run (tests/ and every package's test/ folder).

Child processes of the test process start from a fork server, not by forking it: by the time
the ament_flake8 tests run, the test process holds DDS and executor threads, and a forked child
(flake8's checker pool) can inherit a lock held by one of them and crash or hang.
"""

import multiprocessing

multiprocessing.set_start_method('forkserver', force=True)
