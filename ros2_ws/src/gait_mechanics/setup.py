"""
Install gait_mechanics: with colcon (ament_python) or with pip, no ROS needed.

``pip install ros2_ws/src/gait_mechanics`` into any Python 3.11+ environment puts
``gaitplan`` on PATH and pulls the core's dependencies; the exact versions the suite is
tested with are pinned in ``requirements/``. The lower bounds of install_requires are the
oldest versions the package's tests passed with (numpy 1.26.4, scipy 1.11.4, sympy 1.12.1,
matplotlib 3.8.4, on Python 3.11).  ``pip install 'ros2_ws/src/gait_mechanics[physics]'``
adds mujoco for ``gaitplan physics`` (tested with the version pinned in requirements/python.txt).
"""

from setuptools import find_packages, setup

PACKAGE = 'gait_mechanics'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={PACKAGE: ['py.typed', 'examples/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    python_requires='>=3.11',
    install_requires=[
        'numpy>=1.26.4',
        'scipy>=1.11.4',
        'sympy>=1.12.1',
        'matplotlib>=3.8.4',
        'PyYAML>=6.0.1',
    ],
    # the physics twin (gait_mechanics.physics, gaitplan physics); imported lazily
    extras_require={'test': ['pytest>=8', 'hypothesis>=6.100'], 'physics': ['mujoco>=3.2']},
    zip_safe=False,
    maintainer='Gait suite maintainers',
    maintainer_email='gait-suite@example.org',
    description='Geometric-mechanics core of the gait suite (pure Python, no ROS) and gaitplan',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'gaitplan = gait_mechanics.cli:main',
        ],
    },
)
