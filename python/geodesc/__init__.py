"""GeoDesc learned local descriptors (Luo et al., ECCV 2018) from Python.

The compiled module (geodesc._geodesc, the C++ library under a thin pybind11
layer) is re-exported here whole; geodesc.distributed runs the sharded
pipeline on a Dask cluster. See help(geodesc._geodesc) for the API.
"""
from ._geodesc import *  # noqa: F401,F403  (the public API is the compiled module's)
from ._geodesc import __doc__, __version__  # noqa: F401
