"""Vendor vectors, byte for byte, and encode/decode round trips of the three protocols."""

import pytest

from servo_bridge.protocols import Decoded, NeedMore, ProtocolError
from servo_bridge.protocols import maestro as mp
from servo_bridge.protocols import roboclaw as rp
from servo_bridge.protocols import ssc32 as sp


def _h(text: str) -> bytes:
    return bytes.fromhex(text)


# --- Maestro (Pololu Maestro User's Guide, "Serial Servo Commands") --------------------------

def test_maestro_set_target_vector():
    # Channel 2 to 1500 us = 6000 quarter-us: 6000 = 46 * 128 + 112 -> 0x70, 0x2E.
    assert mp.encode_command(mp.SetTarget(2, 6000)) == _h('84 02 70 2E')


def test_maestro_pololu_protocol_framing():
    # 0xAA, device number, command with MSB cleared, then the same data bytes.
    framing = mp.MaestroFraming('pololu', 12)
    assert mp.encode_command(mp.SetTarget(2, 6000), framing) == _h('AA 0C 04 02 70 2E')


def test_maestro_crc7_vector_and_residue():
    assert mp.crc7(_h('83 01')) == 0x17
    # A message followed by its CRC leaves no remainder (CRC property).
    for msg in (_h('83 01'), _h('84 02 70 2E'), _h('AA 0C 04 02 70 2E')):
        assert mp.crc7(msg + bytes((mp.crc7(msg),))) == 0


def _crc7_by_division(data: bytes) -> int:
    """CRC-7 (x^7 + x^3 + 1), bits LSB first, by polynomial long division (a second method)."""
    bits = [(byte >> i) & 1 for byte in data for i in range(8)]
    reg = 0
    poly = 0b10001001
    for bit in bits + [0] * 7:
        reg = (reg << 1) | bit
        if reg & 0x80:
            reg ^= poly
    # The remainder's bits come out MSB first; Pololu's byte holds them LSB first.
    return int(f'{reg:07b}'[::-1], 2)


@pytest.mark.parametrize('msg', ['83 01', '84 02 70 2E', '9F 02 03 70 2E 40 3E', 'A1', '90 05'])
def test_maestro_crc7_matches_polynomial_division(msg):
    assert mp.crc7(_h(msg)) == _crc7_by_division(_h(msg))


def test_maestro_crc_appended_and_checked():
    framing = mp.MaestroFraming(crc=True)
    data = mp.encode_command(mp.SetTarget(2, 6000), framing)
    assert data == _h('84 02 70 2E') + bytes((mp.crc7(_h('84 02 70 2E')),))
    assert mp.decode_command(data, crc=True) == Decoded(
        mp.MaestroPacket(mp.SetTarget(2, 6000), None), 5)
    bad = data[:-1] + bytes((data[-1] ^ 1,))
    with pytest.raises(ProtocolError, match='CRC'):
        mp.decode_command(bad, crc=True)


def test_maestro_set_multiple_targets_layout():
    # count, first channel, then each target's low 7 bits and high 7 bits (8000 = 62*128+64).
    cmd = mp.SetMultipleTargets(3, (6000, 8000))
    assert mp.encode_command(cmd) == _h('9F 02 03 70 2E 40 3E')


def test_maestro_command_bytes():
    assert mp.encode_command(mp.SetSpeed(5, 140)) == _h('87 05 0C 01')
    assert mp.encode_command(mp.SetAcceleration(5, 4)) == _h('89 05 04 00')
    assert mp.encode_command(mp.GetPosition(3)) == _h('90 03')
    assert mp.encode_command(mp.GetMovingState()) == _h('93')
    assert mp.encode_command(mp.GetErrors()) == _h('A1')
    assert mp.encode_command(mp.GoHome()) == _h('A2')


def test_maestro_replies_little_endian():
    # Get Position of 1500 us = 6000 = 0x1770: low byte first.
    assert mp.decode_position(_h('70 17')) == Decoded(6000, 2)
    assert mp.decode_position(_h('70')) == NeedMore(1)
    assert mp.encode_position_reply(6000) == _h('70 17')
    assert mp.decode_errors(_h('08 00')) == Decoded(mp.ERR_SERIAL_CRC, 2)
    assert mp.decode_moving_state(b'\x01') == Decoded(True, 1)
    with pytest.raises(ProtocolError):
        mp.decode_moving_state(b'\x02')
    with pytest.raises(ProtocolError, match='14-bit'):
        mp.decode_position(_h('FF FF'))


@pytest.mark.parametrize('command', [
    mp.SetTarget(0, 0), mp.SetTarget(23, 16383), mp.SetMultipleTargets(0, (4000, 8000, 6000)),
    mp.SetSpeed(4, 100), mp.SetAcceleration(7, 255), mp.GetPosition(11), mp.GetMovingState(),
    mp.GetErrors(), mp.GoHome()])
@pytest.mark.parametrize('framing', [mp.MaestroFraming(), mp.MaestroFraming('pololu', 7),
                                     mp.MaestroFraming('compact', crc=True),
                                     mp.MaestroFraming('pololu', 127, True)])
def test_maestro_round_trip(command, framing):
    data = mp.encode_command(command, framing)
    device = framing.device_number if framing.protocol == 'pololu' else None
    result = mp.decode_command(data + b'\x84', crc=framing.crc)
    assert result == Decoded(mp.MaestroPacket(command, device), len(data))
    for cut in range(len(data)):
        assert isinstance(mp.decode_command(data[:cut], crc=framing.crc), NeedMore)


def test_maestro_encoder_range_errors_name_the_field():
    with pytest.raises(ProtocolError, match='target'):
        mp.encode_command(mp.SetTarget(0, 16384))
    with pytest.raises(ProtocolError, match='channel'):
        mp.encode_command(mp.SetTarget(24, 6000))
    with pytest.raises(ProtocolError, match='command byte'):
        mp.decode_command(b'\x02')


# --- SSC-32 (SSC-32U User's Guide) -------------------------------------------------------------

def test_ssc32_group_move_text():
    cmd = sp.GroupMove((sp.ServoMove(5, 1600, 750), sp.ServoMove(10, 750)), 2500)
    assert sp.encode_command(cmd) == b'#5P1600S750#10P750T2500\r'


def test_ssc32_decodes_the_manuals_spaced_form():
    line = b'#5 P1600 S750 #10 P750 T2500 \r'
    result = sp.decode_command(line + b'Q\r')
    assert result == Decoded(
        sp.GroupMove((sp.ServoMove(5, 1600, 750), sp.ServoMove(10, 750)), 2500), len(line))


def test_ssc32_queries():
    assert sp.encode_command(sp.QueryMovement()) == b'Q\r'
    assert sp.encode_command(sp.QueryPulse((0, 1))) == b'QP 0 QP 1\r'
    assert sp.decode_movement(b'.') == Decoded(False, 1)
    assert sp.decode_movement(b'+') == Decoded(True, 1)
    with pytest.raises(ProtocolError):
        sp.decode_movement(b'x')
    # One byte per channel, pulse width / 10: 1600 us -> 160, 750 us -> 75.
    assert sp.decode_pulses(bytes((160, 75)), 2) == Decoded((1600, 750), 2)
    assert sp.encode_pulses_reply((1600, 750)) == bytes((160, 75))
    assert sp.decode_pulses(bytes((160,)), 2) == NeedMore(1)
    with pytest.raises(ProtocolError):
        sp.decode_pulses(bytes((20,)), 1)
    assert sp.decode_version(b'SSC32-V2.50USB\r') == Decoded('SSC32-V2.50USB', 15)


@pytest.mark.parametrize('command', [
    sp.GroupMove((sp.ServoMove(0, 1500),)), sp.GroupMove((sp.ServoMove(31, 2500, 65535),), 0),
    sp.GroupMove((sp.ServoMove(1, 0), sp.ServoMove(2, 500, 10)), 65535), sp.QueryMovement(),
    sp.QueryPulse((0, 5, 31)), sp.Version()])
def test_ssc32_round_trip(command):
    data = sp.encode_command(command)
    assert sp.decode_command(data + b'#1') == Decoded(command, len(data))
    assert isinstance(sp.decode_command(data[:-1]), NeedMore)


def test_ssc32_bad_lines_skip_the_whole_line():
    with pytest.raises(ProtocolError) as info:
        sp.decode_command(b'#99P1500\rQ\r')
    assert info.value.skip == 9
    with pytest.raises(ProtocolError, match='pulse'):
        sp.encode_command(sp.GroupMove((sp.ServoMove(0, 100),)))


# --- RoboClaw (RoboClaw User Manual, "Packet Serial") ------------------------------------------

def test_crc16_xmodem_check_value():
    # The CRC catalogue's check value of CRC-16/XMODEM over ASCII "123456789".
    assert rp.crc16(b'123456789') == 0x31C3


def test_roboclaw_reset_encoders_vector():
    assert rp.reset_encoders(0x80) == _h('80 14 49 2D')


def test_roboclaw_command_65_vector():
    data = rp.speed_accel_deccel_position(0x80, 1, accel=1000, speed=2000, deccel=1000,
                                          position=5000, buffer=1)
    assert data == _h('80 41 00 00 03 E8 00 00 07 D0 00 00 03 E8 00 00 13 88 01 9D F9')


def test_roboclaw_read_encoder_reply_vector():
    reply = _h('00 00 03 E8 00 71 36')
    assert rp.decode_reply(reply, 0x80, rp.CMD_READ_ENCODER_M1) == Decoded((1000, 0), 7)
    assert rp.encode_reply(0x80, rp.CMD_READ_ENCODER_M1, (1000, 0)) == reply
    assert rp.read_encoder(0x80, 1) == _h('80 10')
    with pytest.raises(ProtocolError, match='CRC'):
        rp.decode_reply(reply[:-1] + b'\x00', 0x80, rp.CMD_READ_ENCODER_M1)
    assert rp.decode_reply(reply[:4], 0x80, rp.CMD_READ_ENCODER_M1) == NeedMore(3)


def test_roboclaw_ack_and_version():
    assert rp.decode_ack(b'\xff') == Decoded(None, 1)
    with pytest.raises(ProtocolError):
        rp.decode_ack(b'\x00')
    reply = rp.encode_reply(0x80, rp.CMD_READ_VERSION, 'USB Roboclaw 2x7a v4.1.34')
    assert reply[-4:-2] == b'\n\x00'
    assert rp.decode_reply(reply, 0x80, rp.CMD_READ_VERSION) == Decoded(
        'USB Roboclaw 2x7a v4.1.34', len(reply))


@pytest.mark.parametrize('request_', [
    rp.Request(0x80, rp.CMD_RESET_ENCODERS), rp.Request(0x81, rp.CMD_M1_SPEED, (-5000,)),
    rp.Request(0x87, rp.CMD_MIXED_SPEED_ACCEL, (20000, 1500, -1500)),
    rp.Request(0x80, rp.CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION,
               (1, 2, 3, -4, 5, 6, 7, 2**31 - 1, 0)),
    rp.Request(0x80, rp.CMD_MIXED_DUTY, (-32768, 32767)),
    rp.Request(0x80, rp.CMD_READ_ENCODER_M2), rp.Request(0x80, rp.CMD_READ_ENCODERS)])
def test_roboclaw_request_round_trip(request_):
    data = rp.encode_request(request_)
    assert rp.decode_request(data + b'\x80') == Decoded(request_, len(data))
    for cut in range(1, len(data)):
        assert isinstance(rp.decode_request(data[:cut]), NeedMore)


@pytest.mark.parametrize(('command', 'values'), [
    (rp.CMD_READ_ENCODER_M2, (-123456, 2)), (rp.CMD_READ_SPEED_M1, (-300, 1)),
    (rp.CMD_READ_ENCODERS, (7, -7)), (rp.CMD_READ_ISPEEDS, (2**31 - 1, -2**31))])
def test_roboclaw_reply_round_trip(command, values):
    data = rp.encode_reply(0x82, command, values)
    assert rp.decode_reply(data, 0x82, command) == Decoded(values, len(data))
    # The reply CRC covers the address and the command: another address fails.
    with pytest.raises(ProtocolError, match='CRC'):
        rp.decode_reply(data, 0x80, command)


def test_roboclaw_reply_lengths():
    # value(4) status(1) crc(2); two values(8) crc(2); a write's ack.
    assert rp.reply_length(rp.CMD_READ_ENCODER_M1) == 7
    assert rp.reply_length(rp.CMD_READ_ENCODERS) == 10
    assert rp.reply_length(rp.CMD_MIXED_SPEED_ACCEL_DECCEL_POSITION) == 1
    assert rp.reply_length(rp.CMD_READ_VERSION) is None
