"""Symbolic equations of motion: Lagrange's method with Rayleigh dissipation."""

from ._derive import Derivation, Parameter, derive
from ._lagrange import TIME, LagrangeEquations, lagrange_equations

__all__ = ["TIME", "Derivation", "LagrangeEquations", "Parameter", "derive", "lagrange_equations"]
