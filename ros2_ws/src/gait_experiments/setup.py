"""Install gait_experiments (ament_python)."""

from setuptools import find_packages, setup

PACKAGE = 'gait_experiments'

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
    description='rosbag2 recording, replay and analysis of gait experiments',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'recorder_node = gait_experiments.recorder_node:main',
        ],
    },
)
