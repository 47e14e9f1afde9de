"""Install gait_bringup (ament_python)."""

from glob import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'gait_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        (os.path.join('share', PACKAGE, 'config', 'robots'),
         glob(os.path.join('config', 'robots', '*.yaml'))),
        (os.path.join('share', PACKAGE, 'launch'), glob(os.path.join('launch', '*.py'))),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Gait suite maintainers',
    maintainer_email='gait-suite@example.org',
    description='Robot configurations, launch files and gaitctl',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'gaitctl = gait_bringup.gaitctl:main',
        ],
    },
)
