"""
Controller drivers: joint targets -> protocol frames, replies -> joint positions.

One driver per protocol, each writing ONE frame per control tick (Maestro Set Multiple
Targets or concatenated Set Targets, an SSC-32 group move, RoboClaw command 67 for both
motors of an address) and reading positions back in one request per tick where the protocol
allows it. Drivers hold no thread and no ROS; :class:`~servo_bridge.transport.ControllerLink`
calls them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import functools
import math
from typing import Any

from gait_common.hardware_schema import HardwareConfig, MotorChannel, ServoChannel
from gait_common.validation import fail

from .mapping import (counts_to_rad, JointLimit, qpps_to_rad_per_s, qus_to_rad, rad_to_counts,
                      rad_to_qus, rad_to_us, us_to_rad)
from .protocols import Decoded, DecodeResult, maestro, NeedMore, roboclaw, ssc32
from .transport import Readback, SerialTransport

__all__ = [
    'DRIVERS',
    'MaestroDriver',
    'RoboclawDriver',
    'Ssc32Driver',
    'driver_class',
    'maestro_acceleration_units',
    'maestro_speed_units',
    'make_driver',
]

#: Maestro units: speed 0.25 us per 10 ms = 25 us/s; acceleration 0.25 us per 10 ms per
#: 80 ms = 312.5 us/s^2 (User's Guide, "Channel Settings").
US_PER_S_PER_SPEED_UNIT = 25.0
US_PER_S2_PER_ACCEL_UNIT = 312.5
#: The Maestro's own speed and acceleration limits are set this much above the joint limits:
#: the bridge's limiter enforces the joint limits; the controller's are a safety net that
#: must not add lag when commands arrive with jitter.
CONTROLLER_LIMIT_MARGIN = 1.5


def maestro_speed_units(ch: ServoChannel, rad_per_s: float) -> int:
    """Return the Maestro speed limit (1..16383) for a joint speed limit."""
    units = math.ceil(rad_per_s * ch.us_per_rad / US_PER_S_PER_SPEED_UNIT)
    return max(1, min(0x3FFF, units))


def maestro_acceleration_units(ch: ServoChannel, rad_per_s2: float) -> int:
    """Return the Maestro acceleration limit (1..255) for a joint acceleration limit."""
    units = math.ceil(rad_per_s2 * ch.us_per_rad / US_PER_S2_PER_ACCEL_UNIT)
    return max(1, min(255, units))


def _sequence(decoders: Sequence[Callable[[bytes], DecodeResult[Any]]], expected: int = 0
              ) -> Callable[[bytes], DecodeResult[tuple[Any, ...]]]:
    """
    Return a decoder of consecutive replies, one per decoder, in order.

    :param expected: The total length when it is known: the decoder asks for all of it at
        once (one read instead of one per reply).
    """

    def decode(buf: bytes) -> DecodeResult[tuple[Any, ...]]:
        if len(buf) < expected:
            return NeedMore(expected - len(buf))
        frames = []
        used = 0
        for dec in decoders:
            result = dec(buf[used:])
            if isinstance(result, NeedMore):
                return NeedMore(result.needed)
            frames.append(result.frame)
            used += result.consumed
        return Decoded(tuple(frames), used)

    return decode


class MaestroDriver:
    """Pololu Maestro: Set Multiple Targets per tick, Get Position read-back."""

    def __init__(self, config: HardwareConfig, limits: Sequence[JointLimit]) -> None:
        """Build the driver from a validated configuration and the joints' limits."""
        self.config = config
        self.channels = config.channels
        self.joint_names = config.joint_names
        self.limits = tuple(limits)
        s = config.maestro
        framing = 'pololu' if s.protocol == 'pololu' else 'compact'
        self.framing = maestro.MaestroFraming(framing, s.device_number, s.crc)
        chans = sorted(c.channel for c in self.channels)
        self.contiguous = chans == list(range(chans[0], chans[0] + len(chans)))
        self.use_multiple = s.multiple_targets and self.contiguous and len(chans) > 1

    def _encode(self, command: maestro.MaestroCommand) -> bytes:
        return maestro.encode_command(command, self.framing)

    def on_connect(self, transport: SerialTransport) -> str:
        """Clear the error bits (Get Errors answers: the controller is there); set limits."""
        transport.request(self._encode(maestro.GetErrors()), maestro.decode_errors)
        frame = b''
        for ch, lim in zip(self.channels, self.limits, strict=True):
            speed = maestro_speed_units(ch, CONTROLLER_LIMIT_MARGIN * lim.velocity)
            accel = maestro_acceleration_units(ch, CONTROLLER_LIMIT_MARGIN * lim.acceleration)
            frame += self._encode(maestro.SetSpeed(ch.channel, speed))
            frame += self._encode(maestro.SetAcceleration(ch.channel, accel))
        transport.write(frame)
        return (f'Pololu Maestro (device {self.framing.device_number}, {self.framing.protocol}'
                f'{", CRC-7" if self.framing.crc else ""})')

    def frame(self, positions: Sequence[float]) -> bytes:
        """Return the one write that sets every channel's target."""
        targets = {ch.channel: rad_to_qus(ch, p)
                   for ch, p in zip(self.channels, positions, strict=True)}
        if self.use_multiple:
            first = min(targets)
            return self._encode(maestro.SetMultipleTargets(
                first, tuple(targets[first + i] for i in range(len(targets)))))
        return b''.join(self._encode(maestro.SetTarget(c, t)) for c, t in targets.items())

    def write_targets(self, transport: SerialTransport, positions: Sequence[float],
                      velocities: Sequence[float], dt: float) -> None:
        """Write one frame of targets."""
        transport.write(self.frame(positions))

    def hold(self, transport: SerialTransport, positions: Sequence[float]) -> None:
        """Hold: the targets become the measured positions (the servos stop there)."""
        transport.write(self.frame(positions))

    def readback_request(self) -> tuple[bytes, Callable[[bytes], DecodeResult[Any]]]:
        """Return Get Position of every channel (one write) and the decoder of the replies."""
        request = b''.join(self._encode(maestro.GetPosition(ch.channel))
                           for ch in self.channels)
        return request, _sequence([maestro.decode_position] * len(self.channels),
                                  2 * len(self.channels))

    def to_readback(self, values: tuple[Any, ...]) -> Readback:
        """Map the decoded positions (quarter-us) to joint angles."""
        return Readback(tuple(qus_to_rad(ch, v) for ch, v in zip(self.channels, values,
                                                                 strict=True)))

    def readback(self, transport: SerialTransport) -> Readback:
        """Get Position of every channel in one write; replies read together."""
        request, decode = self.readback_request()
        return self.to_readback(transport.request(request, decode))

    def write_and_readback(self, transport: SerialTransport, positions: Sequence[float],
                           velocities: Sequence[float], dt: float) -> Readback:
        """Write the targets and the position requests in one write; read the replies."""
        request, decode = self.readback_request()
        return self.to_readback(transport.request(self.frame(positions) + request, decode))

    def poll_errors(self, transport: SerialTransport) -> int:
        """Get Errors; return 1 if the serial CRC error bit was set since the last call."""
        bits = transport.request(self._encode(maestro.GetErrors()), maestro.decode_errors)
        return 1 if bits & maestro.ERR_SERIAL_CRC else 0


class Ssc32Driver:
    """Lynxmotion SSC-32: one timed group move per tick, ``QP`` read-back."""

    def __init__(self, config: HardwareConfig, limits: Sequence[JointLimit]) -> None:
        """Build the driver from a validated configuration."""
        self.config = config
        self.channels = config.channels
        self.joint_names = config.joint_names
        self.timed = config.ssc32.timed_moves

    def on_connect(self, transport: SerialTransport) -> str:
        """Ask ``VER``; return the firmware version line."""
        version = transport.request(ssc32.encode_command(ssc32.Version()),
                                    ssc32.decode_version)
        return f'Lynxmotion SSC-32 ({version})'

    def frame(self, positions: Sequence[float], time_ms: int | None) -> bytes:
        """Return the group move to ``positions`` (arriving after ``time_ms``)."""
        moves = tuple(ssc32.ServoMove(ch.channel, round(rad_to_us(ch, p)))
                      for ch, p in zip(self.channels, positions, strict=True))
        return ssc32.encode_command(ssc32.GroupMove(moves, time_ms))

    def write_targets(self, transport: SerialTransport, positions: Sequence[float],
                      velocities: Sequence[float], dt: float) -> None:
        """Write one group move, timed to the command interval if configured."""
        time_ms = max(1, min(1000, round(dt * 1000))) if self.timed else None
        transport.write(self.frame(positions, time_ms))

    def hold(self, transport: SerialTransport, positions: Sequence[float]) -> None:
        """Hold: an untimed group move to the measured positions."""
        transport.write(self.frame(positions, None))

    def readback_request(self) -> tuple[bytes, Callable[[bytes], DecodeResult[Any]]]:
        """Return ``QP`` of every channel in one line and the decoder of the reply."""
        request = ssc32.encode_command(ssc32.QueryPulse(tuple(c.channel for c in self.channels)))
        n = len(self.channels)
        return request, lambda b: ssc32.decode_pulses(b, n)

    def to_readback(self, pulses: tuple[int, ...]) -> Readback:
        """Map the decoded pulse widths (us) to joint angles."""
        return Readback(tuple(us_to_rad(ch, us) for ch, us in zip(self.channels, pulses,
                                                                  strict=True)))

    def readback(self, transport: SerialTransport) -> Readback:
        """``QP`` every channel in one line; one byte per channel comes back."""
        request, decode = self.readback_request()
        return self.to_readback(transport.request(request, decode))

    def write_and_readback(self, transport: SerialTransport, positions: Sequence[float],
                           velocities: Sequence[float], dt: float) -> Readback:
        """Write the group move and the ``QP`` line in one write; read the reply."""
        time_ms = max(1, min(1000, round(dt * 1000))) if self.timed else None
        request, decode = self.readback_request()
        return self.to_readback(transport.request(self.frame(positions, time_ms) + request,
                                                  decode))

    def poll_errors(self, transport: SerialTransport) -> int:
        """Return 0: the SSC-32 reports no errors."""
        return 0


class RoboclawDriver:
    """Basicmicro RoboClaw: command 67 (both motors) per tick, encoders and speeds read back."""

    def __init__(self, config: HardwareConfig, limits: Sequence[JointLimit]) -> None:
        """Build the driver from a validated configuration."""
        self.config = config
        self.motors = config.motors
        self.joint_names = config.joint_names
        self.addresses = sorted({m.address for m in self.motors})
        self.deccel = config.roboclaw.deccel_qpps2

    def on_connect(self, transport: SerialTransport) -> str:
        """Read the firmware version of every address."""
        versions = []
        for address in self.addresses:
            versions.append(transport.request(
                roboclaw.encode_request(roboclaw.Request(address, roboclaw.CMD_READ_VERSION)),
                lambda b, a=address: roboclaw.decode_reply(b, a, roboclaw.CMD_READ_VERSION)))
        return 'Basicmicro ' + '; '.join(str(v).strip() for v in versions)

    def _move(self, m: MotorChannel, position: float) -> tuple[int, int, int, int]:
        deccel = self.deccel or m.accel_qpps2
        return (m.accel_qpps2, m.max_speed_qpps, deccel, rad_to_counts(m, position))

    def frame(self, positions: Sequence[float]) -> tuple[bytes, int]:
        """Return the one write of position moves and the number of packets in it."""
        by_address: dict[int, dict[int, tuple[int, int, int, int]]] = {}
        for m, p in zip(self.motors, positions, strict=True):
            by_address.setdefault(m.address, {})[m.motor] = self._move(m, p)
        data = b''
        for address, moves in sorted(by_address.items()):
            if len(moves) == 2:
                data += roboclaw.mixed_speed_accel_deccel_position(address, moves[1], moves[2])
            else:
                (motor, move), = moves.items()
                data += roboclaw.speed_accel_deccel_position(address, motor, *move)
        return data, len(by_address)

    def _acks(self, transport: SerialTransport, count: int) -> None:
        for _ in range(count):
            transport.read_frame(roboclaw.decode_ack)

    def write_targets(self, transport: SerialTransport, positions: Sequence[float],
                      velocities: Sequence[float], dt: float) -> None:
        """Write the position moves of every motor in one write; read the acks."""
        data, count = self.frame(positions)
        transport.write(data)
        self._acks(transport, count)

    def hold(self, transport: SerialTransport, positions: Sequence[float]) -> None:
        """Brake: speed 0 at the deceleration limit, every motor (commands 40, 38, 39)."""
        data = b''
        by_address: dict[int, list[MotorChannel]] = {}
        for m in self.motors:
            by_address.setdefault(m.address, []).append(m)
        for address, motors in sorted(by_address.items()):
            accel = max(self.deccel or m.accel_qpps2 for m in motors)
            if len(motors) == 2:
                data += roboclaw.encode_request(roboclaw.Request(
                    address, roboclaw.CMD_MIXED_SPEED_ACCEL, (accel, 0, 0)))
            else:
                data += roboclaw.encode_request(roboclaw.Request(
                    address, roboclaw.CMD_M1_SPEED_ACCEL + motors[0].motor - 1, (accel, 0)))
        transport.write(data)
        self._acks(transport, len(by_address))

    def _reads(self) -> list[tuple[int, int]]:
        """Return the (address, command) reads of one read-back."""
        reads = []
        for address in self.addresses:
            motors = [m.motor for m in self.motors if m.address == address]
            if len(motors) == 2:
                reads += [(address, roboclaw.CMD_READ_ENCODERS),
                          (address, roboclaw.CMD_READ_ISPEEDS)]
            else:
                reads += [(address, roboclaw.CMD_READ_ENCODER_M1 + motors[0] - 1),
                          (address, roboclaw.CMD_READ_SPEED_M1 + motors[0] - 1)]
        return reads

    def readback_request(self) -> tuple[bytes, Callable[[bytes], DecodeResult[Any]]]:
        """
        Return the read requests of one read-back (one write) and the decoder of the replies.

        Both motors of an address: Read Encoder Counters (78) and Read ISpeeds (79); a single
        motor: Read Encoder (16/17) and Read Speed (18/19). The controller answers in order.
        """
        reads = self._reads()
        request = b''.join(roboclaw.encode_request(roboclaw.Request(a, c)) for a, c in reads)
        decoders = [functools.partial(_reply, address=a, command=c) for a, c in reads]
        expected = sum(roboclaw.reply_length(c) or 0 for _, c in reads)
        return request, _sequence(decoders, expected)

    def to_readback(self, replies: tuple[Any, ...]) -> Readback:
        """Map the decoded counts and speeds to joint angles and rates."""
        counts: dict[tuple[int, int], int] = {}
        speeds: dict[tuple[int, int], int] = {}
        for (address, command), values in zip(self._reads(), replies, strict=True):
            if command == roboclaw.CMD_READ_ENCODERS:
                counts[address, 1], counts[address, 2] = values
            elif command == roboclaw.CMD_READ_ISPEEDS:
                speeds[address, 1], speeds[address, 2] = values
            elif command in (roboclaw.CMD_READ_ENCODER_M1, roboclaw.CMD_READ_ENCODER_M2):
                counts[address, command - roboclaw.CMD_READ_ENCODER_M1 + 1] = values[0]
            else:
                speeds[address, command - roboclaw.CMD_READ_SPEED_M1 + 1] = values[0]
        return Readback(
            tuple(counts_to_rad(m, counts[m.address, m.motor]) for m in self.motors),
            tuple(qpps_to_rad_per_s(m, speeds[m.address, m.motor]) for m in self.motors))

    def readback(self, transport: SerialTransport) -> Readback:
        """Read encoders and speeds of every motor in one write."""
        request, decode = self.readback_request()
        return self.to_readback(transport.request(request, decode))

    def write_and_readback(self, transport: SerialTransport, positions: Sequence[float],
                           velocities: Sequence[float], dt: float) -> Readback:
        """Write the moves and the read requests in one write; read acks and replies."""
        data, count = self.frame(positions)
        request, decode = self.readback_request()
        expected = count + sum(roboclaw.reply_length(c) or 0 for _, c in self._reads())
        replies = transport.request(data + request,
                                    _sequence([roboclaw.decode_ack] * count + [decode],
                                              expected))
        return self.to_readback(replies[-1])

    def poll_errors(self, transport: SerialTransport) -> int:
        """Return 0: reply CRC errors are counted by the transport, nothing to poll."""
        return 0


def _reply(buf: bytes, address: int, command: int) -> DecodeResult[Any]:
    return roboclaw.decode_reply(buf, address, command)


#: The driver of each serial protocol (the protocols are gait_common.hardware_schema's
#: SERIAL_PROTOCOLS: a test checks that every one has its driver, and no other).
DRIVERS: dict[str, type[MaestroDriver | Ssc32Driver | RoboclawDriver]] = {
    'maestro': MaestroDriver, 'ssc32': Ssc32Driver, 'roboclaw': RoboclawDriver,
}


def make_driver(config: HardwareConfig,
                limits: Sequence[JointLimit]) -> MaestroDriver | Ssc32Driver | RoboclawDriver:
    """Return the driver of ``config.protocol`` (see :func:`driver_class`)."""
    return driver_class(config)(config, limits)


def driver_class(config: HardwareConfig) -> type[MaestroDriver | Ssc32Driver | RoboclawDriver]:
    """
    Return the driver class of a validated hardware section.

    :raises RobotConfigError: For a protocol no driver speaks (``mock``: the mock bridge's).
    """
    driver = DRIVERS.get(config.protocol)
    if driver is None:
        if config.is_mock:
            raise fail('hardware.protocol', "'mock' is simulated by mock_bridge_node, not "
                       'the serial bridge')
        raise fail('hardware.protocol', f'no driver for {config.protocol!r}; drivers: '
                   f'{", ".join(DRIVERS)}')
    return driver
