from setuptools import find_packages, setup

package_name = 'hydrotest_plant'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['config/plant.yaml']),
    ],
    install_requires=['setuptools'],
    entry_points={'console_scripts': ['plant = hydrotest_plant.plant_node:main']},
    zip_safe=True,
    maintainer='hydrotest developers',
    maintainer_email='hydrotest@example.com',
    description='Emulated servo-hydraulic rig node.',
    license='Apache-2.0',
)
