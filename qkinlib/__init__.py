"""qkinlib: the library behind the reproduction book; import its submodules directly."""

__version__ = "0.1.0"
