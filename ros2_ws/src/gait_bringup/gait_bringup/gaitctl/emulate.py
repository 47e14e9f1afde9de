"""
``gaitctl emulate maestro|ssc32|roboclaw``: a device emulator on a pty, until Ctrl-C.

Prints the port to give the bridge (``gaitctl up ROBOT --port PATH``). ``--link PATH``
creates a stable symlink to the pty; ``--fault`` injects faults (``drop=0.1``,
``corrupt=0.05``, ``bad_crc=0.1``, ``rx_drop=0.01``, ``delay=0.02``, ``stall``, ``mute``);
``--vanish-every S`` removes the port for ``--vanish-for`` seconds every S seconds.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from typing import Any

from gait_common.hardware_schema import SERIAL_PROTOCOLS

__all__ = ['register', 'run']


def register(subparsers: Any) -> None:
    """Add the ``emulate`` verb."""
    p = subparsers.add_parser('emulate', help='run a controller emulator on a pty',
                              description=__doc__.split('\n\n')[0].strip())
    p.add_argument('device', choices=SERIAL_PROTOCOLS)
    p.add_argument('--baud', type=int, default=115200, help='paced baud rate (default 115200)')
    p.add_argument('--link', default=None, help='create this symlink to the pty')
    p.add_argument('--fault', action='append', default=[], metavar='SPEC',
                   help='fault to inject (repeatable): drop=P corrupt=P bad_crc=P rx_drop=P '
                        'delay=S stall mute')
    p.add_argument('--crc', action='store_true', help='Maestro: expect CRC-7 bytes')
    p.add_argument('--vanish-every', type=float, default=0.0, metavar='S',
                   help='remove the port every S seconds (0: never)')
    p.add_argument('--vanish-for', type=float, default=1.0, metavar='S',
                   help='how long the port stays away (default 1 s)')
    p.add_argument('--seed', type=int, default=0, help='random seed of the faults')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the emulator until interrupted; return the exit code."""
    from servo_bridge.emulators import EMULATORS, parse_faults

    try:
        faults = parse_faults(args.fault)
    except ValueError as exc:
        print(f'gaitctl emulate: {exc}', file=sys.stderr)
        return 2
    kwargs: dict[str, Any] = {'baud': args.baud, 'link': args.link, 'faults': faults,
                              'seed': args.seed}
    if args.device == 'maestro':
        kwargs['crc'] = args.crc
    emulator = EMULATORS[args.device](**kwargs)

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    # Ctrl-C and SIGTERM both stop it (a shell's background job starts with SIGINT ignored).
    signal.signal(signal.SIGINT, interrupt)
    signal.signal(signal.SIGTERM, interrupt)
    with emulator:
        print(emulator.path, flush=True)
        print(f'{args.device} emulator at {args.baud} baud on {emulator.path}; Ctrl-C to stop',
              file=sys.stderr, flush=True)
        try:
            next_vanish = time.monotonic() + args.vanish_every if args.vanish_every else None
            while True:
                time.sleep(0.05)
                if next_vanish is not None and time.monotonic() >= next_vanish:
                    emulator.vanish()
                    print('port vanished', file=sys.stderr, flush=True)
                    time.sleep(args.vanish_for)
                    emulator.restore()
                    print(f'port back on {emulator.path}', file=sys.stderr, flush=True)
                    next_vanish = time.monotonic() + args.vanish_every
        except KeyboardInterrupt:
            pass
    return 0
