"""floewarp's version, in one place (the package, the tables' metadata and the NetCDF attributes)."""

__version__ = "0.1.0"
