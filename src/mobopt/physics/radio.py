r"""Air-to-ground radio model of the drone problems (thesis ch. 8, Table "Parameter configuration").

Path loss in dB at spatial distance :math:`d` (km), for environment :math:`\lambda\in\{LoS, NLoS\}`:

.. math::

   PL^\lambda(d) = A^\lambda + B^\lambda \log_{10}(d / 1\,\mathrm{km}),\qquad
   \mathrm{SNR_{dB}} = P_{tx} - PL^\lambda(d) - N_0 \ge \alpha .

The largest spatial distance meeting the SNR threshold is
:math:`d_{max} = 10^{(P_{tx}-N_0-\alpha-A)/B}` km, and with the drone at altitude :math:`h` over
a street point, the spatial graph distance is :math:`d=\sqrt{g^2+h^2}`, so the coverage radius in
graph distance is :math:`g_{max}=\sqrt{d_{max}^2-h^2}`. With the thesis defaults (NLoS, A = 145.4,
B = 37.5, P_tx = 20 dBm, N_0 = -104 dBm, h = 50 m, alpha = 15 dB) this is 94.6 m (the thesis
rounds it to 95 m).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

__all__ = ["RadioModel", "dbm_to_mw"]


def dbm_to_mw(dbm):
    """Power in mW from dBm (works on arrays)."""
    return np.power(10.0, np.asarray(dbm, dtype=float) / 10.0)


@dataclass(frozen=True)
class RadioModel:
    """Parameters of the drone-to-UE link (defaults: thesis Table "Parameter configuration").

    Attributes
    ----------
    environment : {"nlos", "los"}
        Which path-loss pair sets the coverage radius (the thesis uses the NLoS worst case).
    a_los, b_los, a_nlos, b_nlos : float
        Path-loss intercept (dB) and slope (dB per decade of km).
    p_tx_dbm, noise_dbm : float
        Drone transmit power and noise power.
    altitude_m : float
        Drone altitude h.
    snr_threshold_db : float
        Minimum SNR alpha for a UE to be served.
    bandwidth_mhz, max_ue_bandwidth_mhz : float
        W and W_max of the network-capacity metric.
    """

    environment: str = "nlos"
    a_los: float = 103.8
    b_los: float = 20.9
    a_nlos: float = 145.4
    b_nlos: float = 37.5
    p_tx_dbm: float = 20.0
    noise_dbm: float = -104.0
    altitude_m: float = 50.0
    snr_threshold_db: float = 15.0
    bandwidth_mhz: float = 100.0
    max_ue_bandwidth_mhz: float = 2.0

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    #: Accepted range of every numeric parameter, ``name -> (low, high, low_exclusive)``: wide
    #: around the physics (a slope B <= 0 would make the loss fall with distance, and B -> 0 the
    #: radius 10^(.../B) overflow; P_tx above 60 dBm is a 1 kW transmitter; negative altitudes
    #: or bandwidths have no meaning), so that every derived quantity stays finite.
    RANGES = {
        "a_los": (0.0, 300.0, False),
        "a_nlos": (0.0, 300.0, False),
        "b_los": (1.0, 100.0, False),
        "b_nlos": (1.0, 100.0, False),
        "p_tx_dbm": (-50.0, 60.0, False),
        "noise_dbm": (-200.0, 0.0, False),
        "altitude_m": (0.0, 10_000.0, False),
        "snr_threshold_db": (-50.0, 100.0, False),
        "bandwidth_mhz": (0.0, 100_000.0, True),
        "max_ue_bandwidth_mhz": (0.0, 100_000.0, True),
    }

    #: Largest spatial reach d_max accepted (m): 1000 km, far beyond any drone link; above it
    #: every street point of a city covers every other one.
    MAX_REACH_M = 1.0e6

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def a(self) -> float:
        return self.a_nlos if self.environment == "nlos" else self.a_los

    @property
    def b(self) -> float:
        return self.b_nlos if self.environment == "nlos" else self.b_los

    def path_loss_db(self, d_m):
        """Path loss (dB) at spatial distance ``d_m`` metres (array-friendly; d clipped at 1 m)."""
        d_km = np.maximum(np.asarray(d_m, dtype=float), 1.0) / 1000.0
        return self.a + self.b * np.log10(d_km)

    def received_power_mw(self, g_m):
        """Received power (mW) at graph distance ``g_m`` from the drone's ground point."""
        d = np.hypot(np.asarray(g_m, dtype=float), self.altitude_m)
        return dbm_to_mw(self.p_tx_dbm - self.path_loss_db(d))

    @property
    def noise_mw(self) -> float:
        return float(dbm_to_mw(self.noise_dbm))

    @property
    def d_max_m(self) -> float:
        """Largest spatial distance with SNR >= alpha (m)."""
        exponent = (self.p_tx_dbm - self.noise_dbm - self.snr_threshold_db - self.a) / self.b
        if exponent > math.log10(self.MAX_REACH_M / 1000.0):
            raise ValueError(
                f"the radio model gives d_max = 10^{exponent:.3g} km, beyond the {self.MAX_REACH_M / 1000:g} km "
                "a drone link can reach (check p_tx_dbm, noise_dbm, snr_threshold_db and the path-loss A, B)"
            )
        return 1000.0 * 10.0**exponent

    @property
    def g_max_m(self) -> float:
        """Coverage radius in graph distance (m); ValueError when d_max <= altitude (no coverage)."""
        d = self.d_max_m
        h = self.altitude_m
        if d <= h:
            raise ValueError(
                f"the radio model gives d_max = {d:.2f} m, not above the altitude {h} m: no street point "
                "can be served (raise p_tx_dbm, lower snr_threshold_db or the altitude)"
            )
        return math.sqrt(d * d - h * h)

    def interference_range_m(self, margin_db: float = 30.0) -> float:
        """Graph distance beyond which one drone's power is ``margin_db`` below the noise floor."""
        exponent = (self.p_tx_dbm - self.noise_dbm + margin_db - self.a) / self.b
        d = 1000.0 * 10.0 ** min(exponent, math.log10(self.MAX_REACH_M))  # capped: no overflow
        return math.sqrt(max(d * d - self.altitude_m**2, 0.0))
