"""The version of ridelab, in one place (the package, reports and sweep metadata read it)."""

__version__ = "0.1.0"
