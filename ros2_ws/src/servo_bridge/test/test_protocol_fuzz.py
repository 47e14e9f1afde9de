"""
Hypothesis fuzzing of every decoder: random and mutated inputs.

Each decoder must return ``Decoded`` (consuming 1..len bytes) or ``NeedMore`` (>= 1 byte),
or raise ``ProtocolError``; nothing else. 10 000 inputs in total, split across the decoders.
"""

from collections.abc import Callable
import functools
import random

from hypothesis import given, HealthCheck, settings, strategies as st

from servo_bridge.protocols import Decoded, NeedMore, ProtocolError
from servo_bridge.protocols import maestro as mp
from servo_bridge.protocols import roboclaw as rp
from servo_bridge.protocols import ssc32 as sp

VALID: dict[str, list[bytes]] = {
    'maestro': [mp.encode_command(c, f) for c in (
        mp.SetTarget(2, 6000), mp.SetMultipleTargets(0, (4000, 8000)), mp.SetSpeed(1, 9),
        mp.SetAcceleration(1, 3), mp.GetPosition(4), mp.GetErrors(), mp.GoHome())
        for f in (mp.MaestroFraming(), mp.MaestroFraming('pololu', 12, True))],
    'maestro_reply': [b'\x70\x17', b'\x01', b'\x08\x00'],
    'ssc32': [sp.encode_command(c) for c in (
        sp.GroupMove((sp.ServoMove(0, 1500, 100), sp.ServoMove(1, 1600)), 500),
        sp.QueryMovement(), sp.QueryPulse((0, 1)), sp.Version())],
    'ssc32_reply': [b'.', b'+', bytes((150, 160)), b'SSC32-V2.50USB\r'],
    'roboclaw': [rp.reset_encoders(), rp.speed_accel_deccel_position(0x80, 1, 1000, 2000,
                                                                     1000, 5000, 1),
                 rp.read_encoder(0x80, 2), rp.encode_request(rp.Request(0x80, 37, (5, -5)))],
    'roboclaw_reply': [bytes.fromhex('00 00 03 E8 00 71 36'), b'\xff',
                       rp.encode_reply(0x80, 78, (1, 2)), rp.encode_reply(0x80, 21, 'v4.1')],
}


def _reply(data: bytes, command: int) -> object:
    return rp.decode_reply(data, 0x80, command)


DECODERS: dict[str, list[Callable[[bytes], object]]] = {
    'maestro': [lambda b: mp.decode_command(b), lambda b: mp.decode_command(b, crc=True)],
    'maestro_reply': [mp.decode_position, mp.decode_moving_state, mp.decode_errors],
    'ssc32': [sp.decode_command],
    'ssc32_reply': [sp.decode_movement, lambda b: sp.decode_pulses(b, 2), sp.decode_version],
    'roboclaw': [rp.decode_request],
    'roboclaw_reply': [rp.decode_ack] + [
        functools.partial(_reply, command=c) for c in rp.READ_LAYOUTS],
}

#: 6 groups x 2 strategies x 834 examples = 10 008 inputs.
EXAMPLES = 834


def _check(decoder: Callable[[bytes], object], data: bytes) -> None:
    try:
        result = decoder(data)
    except ProtocolError as exc:
        assert exc.skip >= 1
        return
    if isinstance(result, Decoded):
        assert 1 <= result.consumed <= len(data)
    else:
        assert isinstance(result, NeedMore)
        assert result.needed >= 1


def mutate(group: str, seed: int) -> bytes:
    """Return a valid frame with 1-4 bytes flipped, inserted, deleted, truncated or appended."""
    rng = random.Random(seed)
    data = bytearray(rng.choice(VALID[group]))
    for _ in range(rng.randint(1, 4)):
        op = rng.choice(('flip', 'insert', 'delete', 'truncate', 'append'))
        pos = rng.randrange(max(1, len(data)))
        if op == 'flip' and data:
            data[pos] ^= 1 << rng.randrange(8)
        elif op == 'insert':
            data.insert(pos, rng.randrange(256))
        elif op == 'delete' and data:
            del data[pos]
        elif op == 'truncate':
            del data[pos:]
        else:
            data += rng.randbytes(rng.randint(0, 8))
    return bytes(data)


FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])


def _random_test(group: str):
    @FUZZ
    @given(data=st.binary(max_size=80))
    def test(data: bytes) -> None:
        for decoder in DECODERS[group]:
            _check(decoder, data)
    return test


def _mutated_test(group: str):
    @FUZZ
    @given(seed=st.integers(0, 2**64 - 1))
    def test(seed: int) -> None:
        data = mutate(group, seed)
        for decoder in DECODERS[group]:
            _check(decoder, data)
    return test


test_maestro_commands_random = _random_test('maestro')
test_maestro_commands_mutated = _mutated_test('maestro')
test_maestro_replies_random = _random_test('maestro_reply')
test_maestro_replies_mutated = _mutated_test('maestro_reply')
test_ssc32_commands_random = _random_test('ssc32')
test_ssc32_commands_mutated = _mutated_test('ssc32')
test_ssc32_replies_random = _random_test('ssc32_reply')
test_ssc32_replies_mutated = _mutated_test('ssc32_reply')
test_roboclaw_requests_random = _random_test('roboclaw')
test_roboclaw_requests_mutated = _mutated_test('roboclaw')
test_roboclaw_replies_random = _random_test('roboclaw_reply')
test_roboclaw_replies_mutated = _mutated_test('roboclaw_reply')


def test_valid_frames_decode():
    """The seeds of the mutations are frames the decoders accept."""
    for group in ('maestro', 'ssc32', 'roboclaw'):
        for frame in VALID[group]:
            for decoder in DECODERS[group][:1]:
                if group == 'maestro' and frame[0] == mp.POLOLU_START:
                    result = mp.decode_command(frame, crc=True)
                else:
                    result = decoder(frame)
                assert isinstance(result, Decoded) and result.consumed == len(frame)
