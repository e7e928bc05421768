"""The paper's reported numbers (Nigatu et al., arXiv:2509.07216), each once, with its place.

A claim's ``kind``: ``"value"``, ``"count"`` (exact), ``"upper bound"``, ``"wall time"`` and
``"time ratio"`` (not comparable), ``"setting"`` (used, not checked).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["value", "claim"]

KINDS = ("value", "count", "upper bound", "wall time", "time ratio", "setting")


@dataclass(frozen=True)
class Claim:
    """One number of the paper (a tuple for a printed range), printed at ``where``."""

    key: str
    value: float | tuple[float, float]
    unit: str
    where: str
    text: str
    kind: str = "value"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {self.kind!r}")

    def formatted(self) -> str:
        """The printed value with its unit (``"0.1-0.5 mm"``, ``"93.3"``)."""
        v = self.value
        text = f"{v[0]:g}-{v[1]:g}" if isinstance(v, tuple) else f"{v:g}"
        return f"{text} {self.unit}".strip()


def _claims(*rows: tuple) -> dict[str, Claim]:
    return {r[0]: Claim(*r) for r in rows}


_DUAL_ARM_SPEEDUP = ("dual-arm speed-up over exhaustive", "time ratio")
#: Every number of the paper the book quotes, keyed by :attr:`Claim.key`.
CLAIMS: dict[str, Claim] = _claims(
    ("bins", 512, "", "Sec. III-B1", "levels per parameter at 9 qubits", "count"),
    ("qubits_per_parameter", 9, "", "Sec. V-A", "qubits per continuous parameter", "setting"),
    ("angle_resolution_deg", 0.7, "deg", "Sec. III-B1", "angular resolution at 9 qubits"),
    ("angle_resolution_rad", 0.012, "rad", "Sec. III-B1", "angular resolution at 9 qubits"),
    ("length_bin_m", 0.0037, "m", "Sec. III-B1", "link-length bin on [0.1, 2.0] m"),
    ("qubits_two_dof", 36, "", "Sec. V-C", "qubits of the 2-DoF case", "count"),
    ("qubits_dual_arm", 36, "", "Sec. V-D", "qubits of the dual-arm case", "count"),
    ("depth", 100, "", "Sec. V-A", "circuit depth on ibm_brisbane ('up to')", "upper bound"),
    ("tolerance_mm", (1.0, 5.0), "mm", "Sec. III-B3", "admissible position error", "setting"),
    ("tolerance_deg", (1.0, 3.0), "deg", "Sec. III-B3", "admissible orientation error", "setting"),
    ("accuracy_mm", (0.1, 0.5), "mm", "Sec. V-B, V-E", "positional accuracy", "upper bound"),
    ("angular_precision_deg", (0.1, 0.7), "deg", "Sec. V-E", "angular precision", "upper bound"),
    ("one_dof_quantum_s", 2.0, "s", "Sec. V-E, Fig. 7", "1-DoF quantum time", "wall time"),
    ("one_dof_nelder_mead_s", 1.1, "s", "Sec. V-E, Fig. 7", "1-DoF Nelder-Mead time", "wall time"),
    ("one_dof_speedup", 0.55, "", "Sec. V-E, Fig. 7", "1-DoF speed-up over NM", "time ratio"),
    ("two_dof_time_s", 22.5, "s", "Sec. V-C", "2-DoF quantum time to converge", "wall time"),
    ("two_dof_success", 0.68, "", "Sec. V-C", "2-DoF success probability after mitigation"),
    ("nelder_mead_s", 2100.0, "s", "Sec. V-E, Fig. 7", "2-DoF Nelder-Mead time", "wall time"),
    ("bfgs_s", 2600.0, "s", "Sec. V-E, Fig. 7", "2-DoF BFGS time", "wall time"),
    ("pso_s", 2200.0, "s", "Sec. V-E, Fig. 7", "2-DoF PSO time", "wall time"),
    ("two_dof_speedup", 93.3, "", "Sec. V-E, abstract", "2-DoF speed-up over NM", "time ratio"),
    ("dual_arm_speedup", 9.4, "", "Sec. V-D, V-E", *_DUAL_ARM_SPEEDUP),
)


def claim(key: str) -> Claim:
    """The :class:`Claim` for ``key`` (``ValueError`` listing the keys if unknown).

    Examples
    --------
    >>> claim("depth").kind, claim("accuracy_mm").formatted()
    ('upper bound', '0.1-0.5 mm')
    """
    if key not in CLAIMS:
        raise ValueError(f"key must be one of {sorted(CLAIMS)}, got {key!r}")
    return CLAIMS[key]


def value(key: str):
    """The paper's value for ``key`` (a float, or ``(low, high)`` for a printed range).

    Examples
    --------
    >>> value("bins")
    512
    """
    return claim(key).value
