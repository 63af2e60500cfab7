"""The ``hriplan`` command line; each area registers its commands from its own module."""
