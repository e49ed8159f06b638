"""Installs the MapRF plugin (the package ``projects.maprf``)."""
from setuptools import find_packages, setup


def read_requirements(path):
    with open(path, encoding='utf-8') as f:
        return [
            line.split('#')[0].strip() for line in f
            if line.split('#')[0].strip()
        ]


setup(
    name='maprf',
    version='0.1.0',
    description='MapRF: weakly supervised online HD map construction from '
    '2D labels, as an mmengine plugin.',
    long_description=open('README.md', encoding='utf-8').read(),
    long_description_content_type='text/markdown',
    python_requires='>=3.10',
    packages=find_packages(include=['projects', 'projects.*']),
    package_data={
        'projects.maprf.data_preparation.converters': ['rigs/*.json']},
    install_requires=read_requirements('requirements/runtime.txt'),
    extras_require=dict(tests=read_requirements('requirements/tests.txt')),
    license='Apache-2.0',
)
