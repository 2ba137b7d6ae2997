"""tamwg-mj: the TAM-WG rat-hippocampus navigation model on a MuJoCo wheeled robot."""

__version__ = "0.1.0"
