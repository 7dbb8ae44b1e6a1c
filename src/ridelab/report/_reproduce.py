"""Paper reproductions by id: ``ridelab reproduce <id>``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .._errors import ParameterError, did_you_mean
from ._palli2022 import Reproduction, reproduce_palli2022

__all__ = ["REPRODUCTIONS", "reproduce"]

#: The papers ridelab reproduces, by id.
REPRODUCTIONS: dict[str, Callable[..., Reproduction]] = {"palli2022": reproduce_palli2022}


def reproduce(paper: str, **options: Any) -> Reproduction:
    """Reproduce a paper's numbers by its id.

    Parameters
    ----------
    paper
        A key of :data:`REPRODUCTIONS`, e.g. ``"palli2022"``.
    **options
        Passed on, e.g. ``free_duration`` [s] (see :func:`reproduce_palli2022`).

    Returns
    -------
    Reproduction

    Raises
    ------
    ParameterError
        For an unknown id, listing the known ones.

    Examples
    --------
    >>> try:
    ...     reproduce("smith1999")
    ... except ParameterError as exc:
    ...     print(exc)
    paper: 'smith1999' is not a paper ridelab reproduces; known: palli2022
    """
    if paper not in REPRODUCTIONS:
        hint = did_you_mean(paper, list(REPRODUCTIONS), cutoff=0.5)
        raise ParameterError(
            "paper",
            f"{paper!r} is not a paper ridelab reproduces{hint}; known: "
            f"{', '.join(sorted(REPRODUCTIONS))}",
        )
    return REPRODUCTIONS[paper](**options)
