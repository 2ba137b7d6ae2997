"""MJCF assets of tamwg-mj, shipped inside the wheel as ``tamwg_mj.assets``.

This folder is a package only so that the assets can be found with importlib.resources
from an editable install and from an installed wheel alike.
"""
