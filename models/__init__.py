"""dexlift's shipped model files (URDF, SDFormat, model directives, materials).

Everything under this folder is package data: a non-editable install carries it. The files
are found through one ROS-style ``package.xml`` (package name ``dexlift``), so every model
is addressed as ``package://dexlift/<folder>/<file>``; ``cell.packages`` registers it with
Drake's ``PackageMap``.
"""

from pathlib import Path

MODELS_DIR: Path = Path(__file__).resolve().parent
"""Absolute path of this folder (the ``dexlift`` package root)."""

PACKAGE_XML: Path = MODELS_DIR / "package.xml"
"""The ``package.xml`` that names the ``dexlift`` package."""

PACKAGE_NAME = "dexlift"
