"""Install gait_executor (ament_python)."""

from setuptools import find_packages, setup

PACKAGE = 'gait_executor'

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
    description='Fixed-rate trajectory executor: sampling and streaming to the joints',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'executor_node = gait_executor.executor_node:main',
        ],
    },
)
