"""Names the suite's nodes share (one definition for the publisher and its readers)."""

__all__ = ['LINK_STATUS_NAME']

#: ``DiagnosticStatus.name`` of the serial bridge's link status on /diagnostics.
LINK_STATUS_NAME = 'servo_bridge: serial link'
