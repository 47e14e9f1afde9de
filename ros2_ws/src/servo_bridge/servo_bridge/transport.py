"""
The serial transport: owns one pyserial port and the thread that streams commands over it.

:class:`SerialTransport` opens a device path or a pyserial URL (``loop://``, ``spy://``,
``rfc2217://`` ...), writes frames, reads replies through an incremental decoder with a
reply timeout, detects a vanished port (any ``SerialException``/``OSError`` closes it) and
reopens it with exponential backoff. It is used from a single thread.

:class:`ControllerLink` is that thread. The node hands it the latest joint command
(:meth:`ControllerLink.submit`, non-blocking, keep-last-1) and reads a :class:`LinkStatus`
snapshot; the thread writes one frame per command (all joints in one write), reads back
positions at ``readback_hz``, holds servos or brakes motors when commands stop for
``command_timeout`` (the watchdog), and reconnects when the port returns. The node's
executor never waits on the serial port.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import contextlib
from dataclasses import dataclass, field, replace
import threading
import time
from typing import Any, Protocol, TypeVar

import serial

from .mapping import MotionLimiter
from .protocols import Decoded, DecodeResult, ProtocolError

__all__ = ['ControllerLink', 'Driver', 'LinkStatus', 'Readback', 'SerialTransport',
           'TransportError', 'TransportStats']

T = TypeVar('T')


class TransportError(IOError):
    """The port is gone (``kind='lost'``), or a reply did not arrive (``kind='timeout'``)."""

    def __init__(self, message: str, kind: str) -> None:
        """Store the message and its kind: ``lost``, ``timeout`` or ``closed``."""
        super().__init__(message)
        self.kind = kind


@dataclass
class TransportStats:
    """Counters of one transport (mutable; :class:`LinkStatus` holds frozen copies)."""

    frames_written: int = 0
    bytes_written: int = 0
    bytes_read: int = 0
    replies: int = 0
    timeouts: int = 0
    protocol_errors: int = 0
    crc_errors: int = 0
    stale_bytes: int = 0
    disconnects: int = 0
    reconnects: int = 0
    open_failures: int = 0


class SerialTransport:
    """
    One serial port (device path or pyserial URL) with timeouts, reconnection and counters.

    Use as a context manager (``with SerialTransport(url, 115200) as t: ...``) or call
    :meth:`open`/:meth:`close`. Not thread-safe: one thread uses it.
    """

    def __init__(self, url: str, baud: int, *, reply_timeout: float = 0.1,
                 write_timeout: float = 0.2, backoff_initial: float = 0.05,
                 backoff_max: float = 1.0,
                 opener: Callable[..., Any] = serial.serial_for_url) -> None:
        """Remember the settings; nothing is opened yet."""
        if not url:
            raise ValueError('url: must name a device path or a pyserial URL, got empty.')
        if not reply_timeout > 0:
            raise ValueError(f'reply_timeout: must be > 0, got {reply_timeout}.')
        self.url = url
        self.baud = int(baud)
        self.reply_timeout = float(reply_timeout)
        self.write_timeout = float(write_timeout)
        self.backoff_initial = float(backoff_initial)
        self.backoff_max = float(backoff_max)
        self._opener = opener
        self._port: Any = None
        self._rx = bytearray()
        self._backoff = self.backoff_initial
        self._next_attempt = 0.0
        self.ever_opened = False
        self.last_error = ''
        self.lost_error = ''  # the error that closed the port last (last_error moves on)
        self.stats = TransportStats()

    # --- lifecycle ----------------------------------------------------------------------
    @property
    def is_open(self) -> bool:
        """Return True while the port is open."""
        return self._port is not None

    def open(self) -> None:
        """
        Open the port now.

        :raises TransportError: (``kind='lost'``) when it cannot be opened.
        """
        if self._port is not None:
            return
        try:
            port = self._opener(self.url, baudrate=self.baud, timeout=self.reply_timeout,
                                write_timeout=self.write_timeout)
        except (serial.SerialException, OSError, ValueError) as exc:
            self.stats.open_failures += 1
            self.last_error = f'cannot open {self.url}: {exc}'
            raise TransportError(self.last_error, 'lost') from exc
        self._port = port
        self._rx.clear()
        if self.ever_opened:
            self.stats.reconnects += 1
        self.ever_opened = True
        self.last_error = ''

    def reset_backoff(self) -> None:
        """Restart the backoff from its initial delay (the controller answered)."""
        self._backoff = self.backoff_initial

    def try_reopen(self, now: float) -> bool:
        """Try to open the port if the backoff delay has passed; return True when open."""
        if self._port is not None:
            return True
        if now < self._next_attempt:
            return False
        try:
            self.open()
        except TransportError:
            self._next_attempt = now + self._backoff
            self._backoff = min(self.backoff_max, self._backoff * 2.0)
            return False
        return True

    def back_off(self, now: float) -> None:
        """Close the port and wait the backoff delay before the next open attempt."""
        self.close()
        self._next_attempt = now + self._backoff
        self._backoff = min(self.backoff_max, self._backoff * 2.0)

    def close(self) -> None:
        """Close the port (idempotent)."""
        port, self._port = self._port, None
        self._rx.clear()
        if port is not None:
            with contextlib.suppress(serial.SerialException, OSError):
                port.close()

    def __enter__(self) -> SerialTransport:
        """Open the port."""
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the port."""
        self.close()

    def _lost(self, exc: BaseException, what: str) -> TransportError:
        self.stats.disconnects += 1
        self.last_error = self.lost_error = f'{what} failed on {self.url}: {exc}'
        self.close()
        self._next_attempt = 0.0
        return TransportError(self.last_error, 'lost')

    # --- bytes --------------------------------------------------------------------------
    def _require(self) -> Any:
        if self._port is None:
            raise TransportError(f'port {self.url} is not open.', 'closed')
        return self._port

    def discard_input(self) -> int:
        """Drop bytes that arrived unasked (late replies); return how many."""
        port = self._require()
        try:
            waiting = port.in_waiting
            data = port.read(waiting) if waiting else b''
        except (serial.SerialException, OSError) as exc:
            raise self._lost(exc, 'read') from exc
        dropped = len(self._rx) + len(data)
        self._rx.clear()
        self.stats.stale_bytes += dropped
        self.stats.bytes_read += len(data)
        return dropped

    def write(self, data: bytes) -> None:
        """
        Write one frame (all of ``data`` in one call).

        :raises TransportError: ``lost`` when the port vanished, ``timeout`` when the write
            did not complete within ``write_timeout``.
        """
        port = self._require()
        try:
            port.write(data)
        except serial.SerialTimeoutException as exc:
            self.stats.timeouts += 1
            raise TransportError(f'write timed out on {self.url}', 'timeout') from exc
        except (serial.SerialException, OSError) as exc:
            raise self._lost(exc, 'write') from exc
        self.stats.frames_written += 1
        self.stats.bytes_written += len(data)

    def read_frame(self, decode: Callable[[bytes], DecodeResult[T]],
                   timeout: float | None = None) -> T:
        """
        Read bytes until ``decode`` returns a frame; return it.

        :raises TransportError: ``timeout`` when no complete frame arrives in time (the
            partial bytes, and any arriving within a quarter timeout more, are dropped),
            ``lost`` when the port vanished.
        :raises ProtocolError: When the bytes are corrupt (counted; the input is flushed).
        """
        port = self._require()
        deadline = time.monotonic() + (self.reply_timeout if timeout is None else timeout)
        while True:
            try:
                result = decode(bytes(self._rx))
            except ProtocolError as exc:
                self.stats.protocol_errors += 1
                if 'CRC' in str(exc):
                    self.stats.crc_errors += 1
                self._rx.clear()
                self.discard_input()
                raise
            if isinstance(result, Decoded):
                del self._rx[:result.consumed]
                self.stats.replies += 1
                return result.frame
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self.stats.timeouts += 1
                # A late reply must not pass for the answer to the next request: wait a
                # quarter of the timeout more and drop whatever arrived (stale bytes). Later
                # ones are dropped before the next request; only a reply later than that
                # can still be mistaken for the next one.
                time.sleep(0.25 * self.reply_timeout)
                self.discard_input()
                raise TransportError(f'no reply on {self.url} within '
                                     f'{self.reply_timeout:g} s', 'timeout')
            try:
                waiting = port.in_waiting
                chunk = port.read(max(result.needed, waiting))
            except (serial.SerialException, OSError) as exc:
                raise self._lost(exc, 'read') from exc
            self.stats.bytes_read += len(chunk)
            self._rx.extend(chunk)

    def request(self, data: bytes, decode: Callable[[bytes], DecodeResult[T]],
                timeout: float | None = None) -> T:
        """Write ``data`` (after dropping stale input) and return the decoded reply."""
        port = self._require()
        try:
            stale = bool(self._rx) or bool(port.in_waiting)
        except (serial.SerialException, OSError) as exc:
            raise self._lost(exc, 'read') from exc
        if stale:
            self.discard_input()
        self.write(data)
        return self.read_frame(decode, timeout)


@dataclass(frozen=True)
class Readback:
    """Measured joint positions (rad) and, where the controller reports them, velocities."""

    positions: tuple[float, ...]
    velocities: tuple[float, ...] | None = None


class Driver(Protocol):
    """What the link needs from a controller driver (see :mod:`servo_bridge.drivers`)."""

    joint_names: tuple[str, ...]

    def on_connect(self, transport: SerialTransport) -> str:
        """Check that the controller answers and set it up; return its description."""

    def write_targets(self, transport: SerialTransport, positions: Sequence[float],
                      velocities: Sequence[float], dt: float) -> None:
        """Write one frame that moves every joint toward ``positions``."""

    def write_and_readback(self, transport: SerialTransport, positions: Sequence[float],
                           velocities: Sequence[float], dt: float) -> Readback:
        """Write the frame and the read-back requests in one write; return the read-back."""

    def hold(self, transport: SerialTransport, positions: Sequence[float]) -> None:
        """Hold servos at ``positions`` / brake motors."""

    def readback(self, transport: SerialTransport) -> Readback:
        """Read the measured joint positions."""

    def poll_errors(self, transport: SerialTransport) -> int:
        """Return the number of CRC errors the controller reports since the last call."""


@dataclass(frozen=True)
class LinkStatus:
    """A snapshot of the link for the node: state, last measurements, counters."""

    link_up: bool
    answering: bool
    controller: str
    last_error: str
    streaming: bool
    estopped: bool
    watchdog_tripped: bool
    commanded: tuple[float, ...] | None
    measured: Readback | None
    measured_stamp: float
    readback_rate: float
    watchdog_trips: int
    device_crc_errors: int
    stats: TransportStats = field(default_factory=TransportStats)
    #: The error that took the port down last ('' if it never went down).
    lost_error: str = ''


class ControllerLink:
    """
    The streaming thread between the node and the controller.

    :param transport: The port (opened by :meth:`start` if it is not open yet).
    :param driver: The protocol driver.
    :param limiter: Position, velocity and acceleration limits applied before writing.
    :param command_timeout: Watchdog (s): no command for this long -> hold / brake.
    :param readback_hz: Rate of position read-back.
    """

    #: Consecutive reply timeouts after which the controller counts as not answering.
    UNANSWERED_AFTER = 3

    def __init__(self, transport: SerialTransport, driver: Driver, limiter: MotionLimiter, *,
                 command_timeout: float = 0.25, readback_hz: float = 20.0,
                 errors_hz: float = 2.0, clock: Callable[[], float] = time.monotonic) -> None:
        """Create the link; call :meth:`start` to run it."""
        self.transport = transport
        self.driver = driver
        self.limiter = limiter
        self.command_timeout = float(command_timeout)
        self.readback_period = 1.0 / float(readback_hz)
        self.errors_period = 1.0 / float(errors_hz)
        self._clock = clock
        self._cond = threading.Condition()
        self._thread: threading.Thread | None = None
        self._stop = False
        self._pending: tuple[tuple[float, ...], tuple[float, ...]] | None = None
        self._hold_request = False
        self._streaming = False
        self._estopped = False
        self._tripped = False
        self._last_command = 0.0
        self._last_write = 0.0
        self._commanded: tuple[float, ...] | None = None
        self._measured: Readback | None = None
        self._measured_stamp = 0.0
        self._readback_times: list[float] = []
        self._watchdog_trips = 0
        self._device_crc = 0
        self._controller = ''
        self._unanswered = 0
        self._connected = False
        self._did_readback = False
        self._did_errors = False
        self.events: list[tuple[float, str]] = []

    # --- control from the node (non-blocking) -------------------------------------------
    def start(self) -> None:
        """Start the thread (the port opens or reconnects inside it)."""
        if self._thread is not None:
            return
        self._stop = False
        self._thread = threading.Thread(target=self._run, name='servo-bridge-link', daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        """Stop the thread (holding first if streaming) and close the port."""
        with self._cond:
            if self._streaming:
                self._hold_request = True
            self._stop = True
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        self.transport.close()

    def __enter__(self) -> ControllerLink:
        """Start the link."""
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        """Stop the link."""
        self.stop()

    def submit(self, positions: Sequence[float],
               velocities: Sequence[float] | None = None) -> None:
        """Hand over the latest joint command (joint order); the thread writes it."""
        pos = tuple(float(p) for p in positions)
        vel = tuple(float(v) for v in velocities) if velocities else (0.0,) * len(pos)
        with self._cond:
            self._pending = (pos, vel)
            self._cond.notify_all()

    def set_streaming(self, streaming: bool) -> None:
        """Start or stop streaming commands; stopping holds the servos / brakes the motors."""
        with self._cond:
            if self._streaming and not streaming:
                self._hold_request = True
            if streaming:
                self._estopped = False
                self._tripped = False
                self._last_command = self._clock()
            self._streaming = streaming
            self._pending = None
            self._cond.notify_all()

    def estop(self) -> None:
        """Hold / brake now and ignore commands until streaming is restarted."""
        with self._cond:
            self._estopped = True
            self._hold_request = True
            self._pending = None
            self._cond.notify_all()

    def status(self) -> LinkStatus:
        """Return a snapshot of the link."""
        with self._cond:
            now = self._clock()
            recent = [t for t in self._readback_times if now - t <= 2.0]
            rate = (len(recent) - 1) / (recent[-1] - recent[0]) if len(recent) > 2 else 0.0
            return LinkStatus(
                link_up=self._connected, answering=self._connected and self._unanswered
                < self.UNANSWERED_AFTER, controller=self._controller,
                last_error=self.transport.last_error, streaming=self._streaming,
                estopped=self._estopped, watchdog_tripped=self._tripped,
                commanded=self._commanded, measured=self._measured,
                measured_stamp=self._measured_stamp, readback_rate=rate,
                watchdog_trips=self._watchdog_trips, device_crc_errors=self._device_crc,
                stats=replace(self.transport.stats), lost_error=self.transport.lost_error)

    # --- the thread ---------------------------------------------------------------------
    def _event(self, text: str) -> None:
        self.events.append((self._clock(), text))
        del self.events[:-200]

    def _run(self) -> None:
        next_readback = 0.0
        next_errors = 0.0
        while True:
            with self._cond:
                if self._stop and not self._hold_request:
                    return
            now = self._clock()
            if not self.transport.is_open:
                if self._connected:
                    self._connected = False
                    self._event('link down')
                if self._stop:
                    return
                if not self.transport.try_reopen(now):
                    with self._cond:
                        self._cond.wait(0.02)
                    continue
            if not self._connected:
                try:
                    desc = self.driver.on_connect(self.transport)
                except (TransportError, ProtocolError) as exc:
                    self.transport.last_error = f'controller did not answer: {exc}'
                    self.transport.back_off(self._clock())
                    continue
                self.transport.reset_backoff()
                with self._cond:
                    self._controller = desc
                    self._connected = True
                    self._unanswered = 0
                self._event('link up')
                next_readback = now
            self._did_readback = self._did_errors = False
            try:
                self._cycle(now, next_readback, next_errors)
            except (TransportError, ProtocolError) as exc:
                self._on_error(exc)
            except (serial.SerialException, OSError) as exc:
                self._on_error(self.transport._lost(exc, 'i/o'))
            except Exception as exc:
                self._event(f'unexpected {type(exc).__name__}: {exc}')
                self.transport.last_error = f'internal error: {exc!r}'
                time.sleep(0.05)
            now = self._clock()
            if self._did_readback:
                next_readback = max(next_readback + self.readback_period, now - 0.5 *
                                    self.readback_period)
            if self._did_errors:
                next_errors = now + self.errors_period

    def _on_error(self, exc: Exception) -> None:
        if isinstance(exc, TransportError) and exc.kind == 'timeout':
            self._unanswered += 1
        if isinstance(exc, TransportError) and exc.kind in ('lost', 'closed'):
            self._event(f'lost: {exc}')

    def _cycle(self, now: float, next_readback: float, next_errors: float) -> None:
        with self._cond:
            hold = self._hold_request
            self._hold_request = False
            command = None if (self._estopped or not self._streaming) else self._pending
            self._pending = None
            if command is None and not hold:
                due = min(next_readback, next_errors)
                if self._streaming and not self._tripped and not self._estopped:
                    due = min(due, self._last_command + self.command_timeout)
                wait = due - now
                if wait > 0:
                    self._cond.wait(min(wait, 0.05))
                    command = (None if (self._estopped or not self._streaming)
                               else self._pending)
                    self._pending = None
                    hold = hold or self._hold_request
                    self._hold_request = False
        now = self._clock()
        readback_due = now >= next_readback
        rb: Readback | None = None
        if hold:
            try:
                self._do_hold(now, 'hold')
            except (TransportError, ProtocolError):
                with self._cond:  # retry on the next cycle
                    self._hold_request = True
                raise
        elif command is not None:
            rb = self._write(now, command, readback_due)
        elif (self._streaming and not self._tripped and not self._estopped
              and now - self._last_command > self.command_timeout):
            self._do_hold(now, 'watchdog')  # raises (and retries) if the link fails
            self._tripped = True
            self._watchdog_trips += 1
        if readback_due:
            self._did_readback = True
            if rb is None:
                rb = self.driver.readback(self.transport)
            with self._cond:
                self._measured = rb
                self._measured_stamp = self._clock()
                self._readback_times.append(self._measured_stamp)
                del self._readback_times[:-100]
                self._unanswered = 0
        if now >= next_errors:
            self._did_errors = True
            crc = self.driver.poll_errors(self.transport)
            if crc:
                with self._cond:
                    self._device_crc += crc

    def _write(self, now: float, command: tuple[tuple[float, ...], tuple[float, ...]],
               with_readback: bool = False) -> Readback | None:
        positions, velocities = command
        dt = now - self._last_write
        if (self.limiter.position is None or self._tripped
                or dt > 4 * self.command_timeout):
            start = self._measured.positions if self._measured is not None else positions
            self.limiter.reset(start)
            dt = 0.02
        limited = self.limiter.step(positions, dt, velocities)
        self._last_command = now
        self._last_write = now
        self._tripped = False
        with self._cond:
            self._commanded = tuple(limited)
        if with_readback:
            return self.driver.write_and_readback(self.transport, limited, velocities, dt)
        self.driver.write_targets(self.transport, limited, velocities, dt)
        return None

    def _do_hold(self, now: float, why: str) -> None:
        if self._measured is not None and now - self._measured_stamp < 4 * self.readback_period:
            target = self._measured.positions
        elif self._commanded is not None:
            target = self._commanded
        else:
            return
        self.driver.hold(self.transport, target)
        self.limiter.reset(target)
        with self._cond:
            self._commanded = tuple(target)
        self._event(why)
