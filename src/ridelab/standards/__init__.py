"""Standards, each in its own module with the clauses its constants come from.

* :mod:`ridelab.standards.iso_8608`: road roughness, the road classes and random
  profiles (ISO 8608:2016).
* :mod:`ridelab.standards.iso_2631_1`: the frequency weightings and the comfort
  reactions of whole-body vibration (ISO 2631-1:1997).

Each standard is a namespace of its own (``iso_2631_1.weighting``,
``iso_8608.class_spectrum``): their names belong to their clauses, so they are
not merged here. The standards import nothing of ridelab but its errors.

Examples
--------
>>> from ridelab.standards import iso_8608
>>> iso_8608.class_spectrum("A").gd0
1.6e-05
"""

from . import iso_2631_1, iso_8608

__all__ = ["iso_2631_1", "iso_8608"]
