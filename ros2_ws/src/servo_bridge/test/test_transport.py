"""The transport against pyserial's loop:// and a pty emulator, including a vanishing port."""

import time

import pytest

from servo_bridge.emulators import MaestroEmulator
from servo_bridge.protocols import maestro as mp, ProtocolError
from servo_bridge.transport import SerialTransport, TransportError


def test_loop_url_reads_a_frame():
    with SerialTransport('loop://', 115200, reply_timeout=0.2) as t:
        assert t.is_open
        value = t.request(mp.encode_position_reply(6000), mp.decode_position)
        assert value == 6000
        assert t.stats.frames_written == 1 and t.stats.bytes_written == 2
        assert t.stats.bytes_read == 2 and t.stats.replies == 1
    assert not t.is_open


def test_loop_url_timeout_and_corruption_are_counted():
    with SerialTransport('loop://', 115200, reply_timeout=0.05) as t:
        with pytest.raises(TransportError) as info:
            t.read_frame(mp.decode_position)
        assert info.value.kind == 'timeout'
        assert t.stats.timeouts == 1
        with pytest.raises(ProtocolError):
            t.request(b'\xff\xff\x01\x02', mp.decode_position)
        assert t.stats.protocol_errors == 1
        # The rest of the corrupt reply was flushed: the next request is clean.
        assert t.request(mp.encode_position_reply(100), mp.decode_position) == 100


def test_unasked_bytes_are_dropped_before_a_request():
    with SerialTransport('loop://', 115200, reply_timeout=0.2) as t:
        t.write(b'\x01\x02\x03')  # a late reply, as far as the next request can tell
        time.sleep(0.01)
        assert t.request(mp.encode_position_reply(6000), mp.decode_position) == 6000
        assert t.stats.stale_bytes == 3


def test_unopenable_port_names_it():
    t = SerialTransport('/nonexistent/tty-servo', 115200)
    with pytest.raises(TransportError, match='/nonexistent/tty-servo') as info:
        t.open()
    assert info.value.kind == 'lost'
    assert t.stats.open_failures == 1
    with pytest.raises(TransportError, match='not open'):
        t.write(b'x')


def test_pty_emulator_answers():
    with MaestroEmulator(home_us=1600.0) as emu, SerialTransport(emu.path, 115200) as t:
        request = mp.encode_command(mp.GetPosition(3))
        assert t.request(request, mp.decode_position) == 6400


def _wait(predicate, timeout=3.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def test_vanished_port_is_detected_and_reconnected(tmp_path):
    link = tmp_path / 'maestro'
    request = mp.encode_command(mp.GetPosition(0))
    with MaestroEmulator(link=link) as emu:
        t = SerialTransport(str(link), 115200, reply_timeout=0.1, backoff_initial=0.02,
                            backoff_max=0.1)
        with t:
            assert t.request(request, mp.decode_position) == 6000
            emu.vanish()
            assert not link.exists()
            with pytest.raises(TransportError) as info:
                t.request(request, mp.decode_position)
            assert info.value.kind == 'lost'
            assert not t.is_open and t.stats.disconnects == 1
            assert not t.try_reopen(time.monotonic())
            emu.restore()
            assert _wait(lambda: t.try_reopen(time.monotonic()))
            assert t.request(request, mp.decode_position) == 6000
            assert t.stats.reconnects == 1
            assert t.stats.open_failures >= 1
