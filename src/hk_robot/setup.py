from setuptools import find_packages, setup

package_name = 'hk_robot'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='homeokinesis-ros maintainers',
    maintainer_email='maintainers@homeokinesis-ros.org',
    description='The robot bridge: the graph on a robot behind ROS 2 standard interfaces, in the simulator\'s place',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},   # (setuptools 80 drops tests_require; colcon test reads this)
    entry_points={
        'console_scripts': [
            'bridge_node = hk_robot.node:main',
            'kinematic_robot = hk_robot.kinematic_robot:main',
        ],
    },
)
