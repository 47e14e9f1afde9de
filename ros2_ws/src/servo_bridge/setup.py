"""Install servo_bridge (ament_python)."""

from setuptools import find_packages, setup

PACKAGE = 'servo_bridge'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Gait suite maintainers',
    maintainer_email='gait-suite@example.org',
    description='Serial bridge to servo and motor controllers, emulators, mock bridge',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'servo_bridge_node = servo_bridge.bridge_node:main',
            'mock_bridge_node = servo_bridge.mock_bridge_node:main',
        ],
    },
)
