"""
Controller protocols as pure functions over bytes.

One module per controller family: :mod:`.maestro` (Pololu Maestro), :mod:`.ssc32`
(Lynxmotion SSC-32), :mod:`.roboclaw` (Basicmicro RoboClaw). Every decoder returns
:class:`Decoded` or :class:`NeedMore`, or raises :class:`ProtocolError`.
"""

from .common import Decoded, DecodeResult, NeedMore
from .errors import ProtocolError

__all__ = ['DecodeResult', 'Decoded', 'NeedMore', 'ProtocolError']
