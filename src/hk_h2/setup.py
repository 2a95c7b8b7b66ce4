from setuptools import find_packages, setup

package_name = 'hk_h2'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['policies/*.json']},   # the trained policy that paradigm c runs by default
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='homeokinesis-ros maintainers',
    maintainer_email='maintainers@homeokinesis-ros.org',
    description='H2: goal-directed Q-learning over the pre/post-processing factors b, the goal task and its referee',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},   # (setuptools 80 drops tests_require; colcon test reads this)
    entry_points={
        'console_scripts': [
            'h2_node = hk_h2.node:main',
        ],
    },
)
