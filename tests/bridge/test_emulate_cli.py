"""``gaitctl emulate``: prints the pty path, answers on it, injects faults, stops on Ctrl-C."""

from __future__ import annotations

import signal
import sys

import pytest

from servo_bridge.protocols import ProtocolError, roboclaw as rp, ssc32 as sp
from servo_bridge.transport import SerialTransport

GAITCTL = 'import sys; from gait_bringup.gaitctl import main; sys.exit(main(sys.argv[1:]))'


def test_gaitctl_emulate_serves_until_interrupted(spawn, wait_until, tmp_path):
    link = tmp_path / 'ssc32'
    proc = spawn([sys.executable, '-c', GAITCTL, 'emulate', 'ssc32', '--baud', '115200',
                  '--link', str(link)])
    wait_until(lambda: str(link) in proc.output(), 20, what='the printed port')
    assert proc.output().splitlines()[0] == str(link)
    with SerialTransport(str(link), 115200, reply_timeout=0.5) as t:
        assert t.request(sp.encode_command(sp.Version()), sp.decode_version).startswith('SSC32')
    proc.signal(signal.SIGINT)
    proc.popen.wait(10)
    assert proc.popen.returncode == 0
    assert not link.exists()


def test_gaitctl_emulate_bad_crc_fault(spawn, wait_until, tmp_path):
    link = tmp_path / 'roboclaw'
    proc = spawn([sys.executable, '-c', GAITCTL, 'emulate', 'roboclaw', '--link', str(link),
                  '--fault', 'bad_crc=1'])
    wait_until(lambda: str(link) in proc.output(), 20, what='the printed port')
    with SerialTransport(str(link), 115200, reply_timeout=0.5) as t:
        with pytest.raises(ProtocolError, match='CRC'):
            t.request(rp.read_encoder(0x80, 1), lambda b: rp.decode_reply(b, 0x80, 16))
        assert t.stats.crc_errors == 1


def test_gaitctl_emulate_rejects_unknown_fault(spawn, wait_until):
    proc = spawn([sys.executable, '-c', GAITCTL, 'emulate', 'maestro', '--fault', 'gremlins'])
    proc.popen.wait(20)
    assert proc.popen.returncode == 2
    assert 'unknown' in proc.output()
