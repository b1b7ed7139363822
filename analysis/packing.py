"""Packings inside the six rigid walls: the case ``[packing]`` schema and packing labels.

(Fabric statistics, lattice and random-packing descriptions are added here as they are built.)
"""
from __future__ import annotations

from typing import Any

from analysis.schema import Field, positive


def packing_fields() -> dict[str, Field]:
    """Schema of the case ``[packing]`` table."""
    return {
        "kind": Field(str, "single_grain", "-", "Packing inside the six rigid walls.", choices=("single_grain",)),
        "radius_m": Field(float, 1.0e-3, "m", "Grain radius R (mean radius for polydisperse packings).",
                          check=positive),
    }


def validate_packing(config: dict[str, Any]) -> None:
    """Cross-field checks of a validated case's ``[packing]`` table (raises CaseError)."""


def packing_label(config: dict[str, Any]) -> str:
    """The ``packing`` column of result tables, e.g. ``single_grain``."""
    return config["packing"]["kind"]
