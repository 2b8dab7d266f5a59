from setuptools import find_packages, setup

package_name = 'hydrotest_model'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['rigs/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hydrotest developers',
    maintainer_email='hydrotest@example.com',
    description='Pure Python servo-hydraulic test rig model (no ROS imports).',
    license='Apache-2.0',
)
