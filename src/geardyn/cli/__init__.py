"""The ``geardyn`` command line: a thin layer over the library."""
