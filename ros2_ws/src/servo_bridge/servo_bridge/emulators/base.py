"""
The common machinery of the device emulators: a pty, byte pacing, faults, a thread.

An emulator opens a pseudo-terminal with :func:`os.openpty`, puts it in raw mode and serves
its protocol on the master side; the bridge opens the slave path (or a stable symlink to it,
``link=...``, which survives :meth:`PtyEmulator.vanish` / :meth:`PtyEmulator.restore` the way
``/dev/serial/by-id`` names survive a USB replug). A pty has no baud rate, so the emulator
paces what it accepts and what it sends at ``baud`` with 10 bits per byte (start, 8 data,
stop), as a real UART link would. :class:`Faults` injects dropped and corrupted bytes, bad
CRCs, slow replies, a stalled actuator, a mute device; ``vanish``/``restore`` remove and bring
back the port.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
import contextlib
from dataclasses import dataclass
import errno
import os
from pathlib import Path
import random
import select
import threading
import time
import tty
from typing import Any

from ..protocols import Decoded, DecodeResult, ProtocolError

__all__ = ['BITS_PER_BYTE', 'Faults', 'PtyEmulator', 'parse_faults']

BITS_PER_BYTE = 10


@dataclass
class Faults:
    """
    Fault injection settings (change them at any time; the emulator reads them per reply).

    :param drop_rate: Probability that a reply byte is lost.
    :param corrupt_rate: Probability that a reply has one bit flipped.
    :param bad_crc_rate: Probability that a CRC-carrying reply has a wrong CRC.
    :param rx_drop_rate: Probability that a byte from the host is lost.
    :param reply_delay: Extra seconds before each reply.
    :param stall: Actuators do not move (a blocked motor or servo).
    :param mute: The device reads commands but never answers.
    """

    drop_rate: float = 0.0
    corrupt_rate: float = 0.0
    bad_crc_rate: float = 0.0
    rx_drop_rate: float = 0.0
    reply_delay: float = 0.0
    stall: bool = False
    mute: bool = False


_FAULT_KEYS = {'drop': 'drop_rate', 'corrupt': 'corrupt_rate', 'bad_crc': 'bad_crc_rate',
               'rx_drop': 'rx_drop_rate', 'delay': 'reply_delay'}


def parse_faults(specs: Sequence[str]) -> Faults:
    """
    Parse fault specifications into :class:`Faults`.

    Items: ``drop=0.1``, ``corrupt=0.05``, ``bad_crc=0.1``, ``rx_drop=0.01``, ``delay=0.02``,
    ``stall``, ``mute``.

    :raises ValueError: Naming the bad item.
    """
    faults = Faults()
    for spec in specs:
        key, _, value = spec.partition('=')
        key = key.strip().replace('-', '_')
        if key in ('stall', 'mute') and not value:
            setattr(faults, key, True)
            continue
        if key not in _FAULT_KEYS:
            raise ValueError(f'fault: unknown {key!r}; known: {", ".join(_FAULT_KEYS)}, '
                             'stall, mute.')
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f'fault {key}: not a number: {value!r}.') from None
        if number < 0 or (key != 'delay' and number > 1):
            raise ValueError(f'fault {key}: out of range: {number}.')
        setattr(faults, _FAULT_KEYS[key], number)
    return faults


class PtyEmulator:
    """
    A device on a pty. Subclasses implement :meth:`decode`, :meth:`handle` and :meth:`update`.

    Use as a context manager; :attr:`path` is what the bridge opens.
    """

    #: Name used in logs and by ``gaitctl emulate``.
    name = 'device'
    #: Bytes taken from the pty per read (a UART receive FIFO), so pacing is byte-accurate.
    FIFO = 64

    def __init__(self, *, baud: int = 115200, link: str | os.PathLike[str] | None = None,
                 faults: Faults | None = None, pace: bool = True, seed: int = 0) -> None:
        """Configure the emulator; :meth:`start` opens the pty."""
        self.baud = int(baud)
        self.link = Path(link) if link is not None else None
        self.faults = faults or Faults()
        self.pace = pace
        self.lock = threading.RLock()
        self._rng = random.Random(seed)
        self._master = -1
        self._slave = -1
        self._slave_name = ''
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._present = threading.Event()
        self._rx = bytearray()
        self._rx_times: deque[float] = deque()
        self._tx: deque[tuple[float, bytes]] = deque()
        self._rx_clock = 0.0
        self._tx_clock = 0.0
        self._last_update = time.monotonic()
        self.log: deque[tuple[float, Any]] = deque(maxlen=5000)
        self.frames = 0
        self.bytes_in = 0
        self.bytes_out = 0
        self.protocol_errors = 0
        self.crc_errors = 0
        self.internal_errors: list[str] = []

    # --- pty ------------------------------------------------------------------------------
    @property
    def path(self) -> str:
        """Return the path the bridge opens (the symlink if one was asked for)."""
        return str(self.link) if self.link is not None else self._slave_name

    def _open_pty(self) -> None:
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        self._slave_name = os.ttyname(slave)
        if self.link is not None:
            tmp = self.link.with_name(self.link.name + '.tmp')
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
            tmp.symlink_to(self._slave_name)
            tmp.replace(self.link)
        self._rx.clear()
        self._rx_times.clear()
        self._tx.clear()
        self._present.set()

    def _close_pty(self) -> None:
        self._present.clear()
        if self.link is not None:
            with contextlib.suppress(FileNotFoundError):
                self.link.unlink()
        for fd in (self._master, self._slave):
            if fd >= 0:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._master = self._slave = -1

    def start(self) -> PtyEmulator:
        """Open the pty and start serving; return self."""
        if self._thread is None:
            self._open_pty()
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name=f'{self.name}-emulator',
                                            daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the pty."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        with self.lock:
            self._close_pty()

    def vanish(self) -> None:
        """Make the port disappear (the bridge's reads and writes fail, the path is gone)."""
        with self.lock:
            self._close_pty()

    def restore(self) -> None:
        """Bring the port back (a new pty; the symlink, if any, points at it again)."""
        with self.lock:
            if self._master < 0:
                self._open_pty()

    @property
    def present(self) -> bool:
        """Return True while the port exists."""
        return self._present.is_set()

    def __enter__(self) -> PtyEmulator:
        """Start the emulator."""
        return self.start()

    def __exit__(self, *exc: object) -> None:
        """Stop the emulator."""
        self.stop()

    # --- for subclasses ---------------------------------------------------------------------
    def decode(self, buf: bytes) -> DecodeResult[Any]:
        """Decode one host command from the front of ``buf``."""
        raise NotImplementedError

    def handle(self, frame: Any, now: float) -> bytes:
        """Apply one command; return the reply bytes (empty for none)."""
        raise NotImplementedError

    def update(self, dt: float) -> None:
        """Advance the actuator dynamics by ``dt`` seconds."""

    def corrupt_crc(self, reply: bytes) -> bytes:
        """Return ``reply`` with a wrong CRC (protocols without CRC return it unchanged)."""
        return reply

    # --- the thread ---------------------------------------------------------------------------
    def _byte_time(self, n: int) -> float:
        return n * BITS_PER_BYTE / self.baud if self.pace else 0.0

    def _advance(self) -> None:
        now = time.monotonic()
        dt = now - self._last_update
        self._last_update = now
        if dt > 0:
            with self.lock:
                self.update(0.0 if self.faults.stall else dt)
                if self.faults.stall:
                    self.on_stall()

    def on_stall(self) -> None:
        """Apply a stall to the actuators (called every loop while stalled)."""

    def _run(self) -> None:
        """
        Serve the pty as a full-duplex UART at ``baud``.

        Every byte from the host gets an arrival time on the receive line (back to back at
        10 bits per byte, never before it was written); a command is handled when its last
        byte has arrived. A reply is queued on the transmit line, which runs independently,
        and written to the pty when its last byte would have been sent.
        """
        while not self._stop.is_set():
            try:
                with self.lock:  # vanish()/restore() from other threads wait for this step
                    self._advance()
                    now = time.monotonic()
                    self._flush_tx(now)
                    next_rx = self._process(now)
                    master = self._master
            except Exception as exc:  # a device model bug must not kill the device
                self.internal_errors.append(repr(exc))
                del self.internal_errors[:-20]
                self._rx.clear()
                self._rx_times.clear()
                continue
            if master < 0:
                with self.lock:
                    self._rx.clear()
                    self._rx_times.clear()
                    self._tx.clear()
                time.sleep(0.005)
                continue
            events = [t for t in (next_rx, self._tx[0][0] if self._tx else None)
                      if t is not None]
            timeout = max(0.0, min([now + 0.003, *events]) - now)
            # Read only as far ahead as a receive FIFO: back-pressure on the writer.
            room = self._rx_clock - now < self.FIFO * self._byte_time(1)
            if not room:
                time.sleep(timeout)
                continue
            try:
                ready, _, _ = select.select([master], [], [], timeout)
            except (OSError, ValueError):
                continue
            if ready:
                self._read(master)

    def _read(self, master: int) -> None:
        with self.lock:
            if self._master != master:  # vanished meanwhile
                return
            try:
                chunk = os.read(master, self.FIFO)
            except BlockingIOError:
                return
            except OSError as exc:
                if exc.errno != errno.EIO:  # EIO: no slave open at the moment
                    raise
                chunk = b''
        if not chunk:
            time.sleep(0.005)
            return
        now = time.monotonic()
        bt = self._byte_time(1)
        start = max(self._rx_clock, now - bt)
        if self.faults.rx_drop_rate:
            chunk = bytes(b for b in chunk if self._rng.random() >= self.faults.rx_drop_rate)
        for i in range(len(chunk)):
            self._rx_times.append(start + (i + 1) * bt)
        self._rx_clock = start + len(chunk) * bt
        self._rx.extend(chunk)
        self.bytes_in += len(chunk)

    def _process(self, now: float) -> float | None:
        """Handle every command that has fully arrived; return when the next one will."""
        while self._rx:
            try:
                result = self.decode(bytes(self._rx))
            except ProtocolError as exc:
                self.protocol_errors += 1
                if 'CRC' in str(exc):
                    self.crc_errors += 1
                self.on_protocol_error(exc)
                self._drop_rx(exc.skip)
                continue
            if not isinstance(result, Decoded):
                return None
            due = self._rx_times[result.consumed - 1]
            if due > now:
                return due
            self._drop_rx(result.consumed)
            self._advance()
            handled = time.monotonic()
            with self.lock:
                self.frames += 1
                self.log.append((handled, result.frame))
                reply = self.handle(result.frame, handled)
            if reply:
                self._queue_reply(reply, handled)
        return None

    def _drop_rx(self, count: int) -> None:
        del self._rx[:count]
        for _ in range(min(count, len(self._rx_times))):
            self._rx_times.popleft()

    def on_protocol_error(self, exc: ProtocolError) -> None:
        """Record that a command could not be decoded (e.g. set an error bit)."""

    def _queue_reply(self, reply: bytes, now: float) -> None:
        f = self.faults
        if f.mute:
            return
        if f.bad_crc_rate and self._rng.random() < f.bad_crc_rate:
            reply = self.corrupt_crc(reply)
        if f.corrupt_rate and self._rng.random() < f.corrupt_rate:
            data = bytearray(reply)
            data[self._rng.randrange(len(data))] ^= 1 << self._rng.randrange(8)
            reply = bytes(data)
        if f.drop_rate:
            reply = bytes(b for b in reply if self._rng.random() >= f.drop_rate)
        if not reply:
            return
        start = max(self._tx_clock, now + f.reply_delay)
        self._tx_clock = start + self._byte_time(len(reply))
        self._tx.append((self._tx_clock, reply))

    def _flush_tx(self, now: float) -> None:
        while self._tx and self._tx[0][0] <= now:
            _, data = self._tx.popleft()
            with self.lock:
                if self._master < 0:
                    continue
                with contextlib.suppress(BlockingIOError, OSError):
                    os.write(self._master, data)
                    self.bytes_out += len(data)
