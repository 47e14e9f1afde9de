"""
Device emulators on a pty: Pololu Maestro, Lynxmotion SSC-32, Basicmicro RoboClaw.

Each speaks its protocol on a pseudo-terminal, paces bytes at the configured baud rate,
models its actuators and injects faults (see :mod:`.base`).
"""

from .base import Faults, parse_faults, PtyEmulator
from .maestro import MaestroEmulator
from .roboclaw import RoboclawEmulator
from .ssc32 import Ssc32Emulator

__all__ = ['EMULATORS', 'Faults', 'MaestroEmulator', 'PtyEmulator', 'RoboclawEmulator',
           'Ssc32Emulator', 'parse_faults']

#: Emulator classes by protocol name.
EMULATORS: dict[str, type[PtyEmulator]] = {
    'maestro': MaestroEmulator, 'ssc32': Ssc32Emulator, 'roboclaw': RoboclawEmulator,
}
