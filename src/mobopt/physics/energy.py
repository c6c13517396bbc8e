r"""The first-order radio energy model (thesis ch. 5 and ch. 7; Heinzelman et al. 2002).

Sending one :math:`l`-bit packet over a link of length :math:`d` costs

.. math::

   E_t(l, d) = \begin{cases} l\,E_{elec} + l\,E_{fs}\,d^2 & d \le d_0 \\
                             l\,E_{elec} + l\,E_{mp}\,d^4 & d > d_0 \end{cases}

and receiving it costs :math:`E_r(l) = l\,E_{elec}`; sensing costs :math:`l\,E_{sens}` and
aggregation :math:`E_{aggr}` per bit per packet merged. All values are in joules.

The two amplifier branches meet where :math:`E_{fs} d^2 = E_{mp} d^4`, at
:math:`d_0 = \sqrt{E_{fs}/E_{mp}}` (87.706 m with the thesis constants). The thesis rounds this
to 87 m, which makes :math:`E_t` jump down by about 1.6 % as :math:`d` passes 87 m; mobopt uses the
crossover by default (:data:`D0`) and keeps the printed value by name (:data:`D0_THESIS`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

__all__ = [
    "E_ELEC",
    "E_FS",
    "E_MP",
    "E_SENS",
    "E_AGGR",
    "D0",
    "D0_THESIS",
    "crossover_distance",
    "RadioEnergy",
    "THESIS_RADIO",
    "transmit",
    "receive",
    "sense",
    "aggregate",
]

E_ELEC = 50e-9  #: electronics, J/bit
E_FS = 10e-12  #: free-space amplifier, J/bit/m^2
E_MP = 0.0013e-12  #: multipath amplifier, J/bit/m^4
E_SENS = 1e-9  #: sensing, J/bit
E_AGGR = 5e-9  #: aggregation, J/bit/packet
D0_THESIS = 87.0  #: the thesis's printed threshold, m


def crossover_distance(e_fs: float = E_FS, e_mp: float = E_MP) -> float:
    r"""Distance where the two amplifier terms are equal, :math:`\sqrt{E_{fs}/E_{mp}}` (m)."""
    return math.sqrt(e_fs / e_mp)


D0 = crossover_distance()  #: default threshold: the crossover, 87.706 m


@dataclass(frozen=True)
class RadioEnergy:
    """Constants of the first-order radio model (defaults: the thesis's Table of parameters).

    ``d0=None`` means the crossover :math:`\\sqrt{E_{fs}/E_{mp}}` of the instance's own
    constants, so that overriding ``e_fs`` or ``e_mp`` keeps the model continuous.
    """

    e_elec: float = E_ELEC
    e_fs: float = E_FS
    e_mp: float = E_MP
    e_sens: float = E_SENS
    e_aggr: float = E_AGGR
    d0: float | None = None

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None and f.name == "d0":
                continue
            if not (
                isinstance(v, (int, float))
                and not isinstance(v, bool)
                and math.isfinite(v)
                and v >= 0
            ):
                raise ValueError(f"radio.{f.name} must be a finite number >= 0, got {v!r}")
        if self.d0 is None and (self.e_fs <= 0 or self.e_mp <= 0):
            raise ValueError(
                "radio.d0 must be given when e_fs or e_mp is 0 (the crossover is undefined)"
            )

    @property
    def threshold(self) -> float:
        """The distance :math:`d_0` in use (m)."""
        return crossover_distance(self.e_fs, self.e_mp) if self.d0 is None else float(self.d0)

    def to_dict(self) -> dict:
        return asdict(self)

    def transmit(self, bits, distance):
        """Energy (J) to send ``bits`` over ``distance`` metres (numpy broadcasting)."""
        d = np.asarray(distance, dtype=float)
        amp = np.where(d <= self.threshold, self.e_fs * d * d, self.e_mp * (d * d) * (d * d))
        return np.asarray(bits, dtype=float) * (self.e_elec + amp)

    def receive(self, bits):
        """Energy (J) to receive ``bits``."""
        return np.asarray(bits, dtype=float) * self.e_elec

    def sense(self, bits):
        """Energy (J) to sense ``bits``."""
        return np.asarray(bits, dtype=float) * self.e_sens

    def aggregate(self, bits, packets):
        """Energy (J) to merge ``packets`` packets of ``bits`` bits into one."""
        return np.asarray(bits, dtype=float) * self.e_aggr * np.asarray(packets, dtype=float)


#: The thesis's constants with its printed threshold of 87 m.
THESIS_RADIO = RadioEnergy(d0=D0_THESIS)
_DEFAULT = RadioEnergy()


def transmit(bits, distance, *, radio: RadioEnergy | None = None, d0: float | None = None):
    """:math:`E_t(l, d)` in J (vectorised); thesis constants and the crossover ``d0`` by default.

    >>> round(float(transmit(4000, 30.0)) * 1e6, 3)  # microjoules
    236.0
    """
    r = radio or _DEFAULT
    if d0 is not None:
        r = RadioEnergy(r.e_elec, r.e_fs, r.e_mp, r.e_sens, r.e_aggr, d0)
    return r.transmit(bits, distance)


def receive(bits, *, radio: RadioEnergy | None = None):
    """:math:`E_r(l) = l E_{elec}` in J (vectorised).

    >>> round(float(receive(4000)) * 1e6, 3)
    200.0
    """
    return (radio or _DEFAULT).receive(bits)


def sense(bits, *, radio: RadioEnergy | None = None):
    """:math:`l E_{sens}` in J."""
    return (radio or _DEFAULT).sense(bits)


def aggregate(bits, packets, *, radio: RadioEnergy | None = None):
    """:math:`l E_{aggr}` per packet merged, in J."""
    return (radio or _DEFAULT).aggregate(bits, packets)
