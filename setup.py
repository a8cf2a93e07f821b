"""ament_python package nao_evo: the sim node, the walk primitive, the vision node and the GA orchestrator."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "nao_evo"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["nao_sim_node*", "ak_motion*", "ak_vision*", "nao_evo*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/urdf", glob("urdf/*.urdf")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/docs", glob("docs/*.md")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="nao_evo developers",
    maintainer_email="nao-evo@example.org",
    description="Evolving floor-specific NAO walk parameters over ROS 2 in PyBullet",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "nao_sim_node = nao_sim_node.node:main",
            "hold_posture = nao_sim_node.hold_posture:main",
            "ak_motion = ak_motion.node:main",
            "ak_vision = ak_vision.node:main",
            "ga_orchestrator = nao_evo.orchestrator:main",
            "nao_evo_report = nao_evo.report:main",
        ],
    },
)
