"""servo_bridge serves exactly the robot-file schema's serial protocols, and refuses mock."""

import importlib
import re

from gait_common.hardware_schema import (MOCK_PROTOCOL, PROTOCOLS, SERIAL_PROTOCOLS,
                                         SERVO_CHANNELS)
from gait_common.robot_config import load_robot, RobotConfigError
import pytest

from servo_bridge.drivers import DRIVERS, make_driver
from servo_bridge.emulators import EMULATORS


def test_every_serial_protocol_of_the_schema_has_a_driver_an_emulator_and_a_codec():
    assert set(PROTOCOLS) == {*SERIAL_PROTOCOLS, MOCK_PROTOCOL}
    assert set(DRIVERS) == set(SERIAL_PROTOCOLS)
    assert set(EMULATORS) == set(SERIAL_PROTOCOLS)
    for name in SERIAL_PROTOCOLS:
        importlib.import_module(f'servo_bridge.protocols.{name}')


@pytest.mark.parametrize('protocol', sorted(SERVO_CHANNELS))
def test_the_schemas_channel_count_is_the_codecs(protocol):
    codec = importlib.import_module(f'servo_bridge.protocols.{protocol}')
    assert SERVO_CHANNELS[protocol] == codec.MAX_CHANNELS


def test_a_simulated_robot_has_no_driver():
    hardware = load_robot('sim_trikke').hardware
    assert hardware.is_mock and hardware.joint_names == ()
    with pytest.raises(RobotConfigError, match=r"^hardware\.protocol: 'mock' is simulated by "
                                               r'mock_bridge_node, not the serial bridge\.$'):
        make_driver(hardware, [])


def test_the_serial_bridge_refuses_a_simulated_robot_naming_the_file():
    from servo_bridge.bridge_node import load_setup

    path = load_robot('sim_trikke').path
    message = f"^{re.escape(str(path))}: hardware\\.protocol: 'mock' is simulated"
    with pytest.raises(RobotConfigError, match=message):
        load_setup('sim_trikke')
    setup = load_setup('lego_pivoting_snake', port='loop://')
    assert setup.hardware.port == 'loop://' and setup.hardware.protocol == 'maestro'
