"""Storage at the wind bus: the paper's feedforward (16) in a multi-machine grid.

The OMIB's UPFC storage of the paper cancels the variation of the mechanical power
around its set point, P_upfc = P_mref - P_m (Eq. 16). At the wind bus the same law asks
the storage for P_request = P_mref - P_wind, so that the plant and storage together
inject P_mref. The storage:

- energy capacity E_max [J], state of charge SoC = E / E_max within [soc_min, soc_max];
- power limit P_max [W] both ways;
- one-way efficiency eta: charging with P < 0 stores eta |P| dt, discharging with P > 0
  takes P dt / eta;
- when a limit binds, it delivers what it can (the rest is left to the grid).
E_max or P_max of None means unlimited (the sizing runs: what the law asks for).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional


class StorageError(ValueError):
    pass


@dataclass
class Storage:
    p_mref: float                   # W, the set point of the feedforward
    e_max: Optional[float] = None   # J
    p_max: Optional[float] = None   # W
    soc0: float = 0.5
    soc_min: float = 0.1
    soc_max: float = 0.9
    eta: float = 0.95
    energy: float = field(init=False)      # J stored
    delivered: float = field(init=False, default=0.0)  # J delivered to the grid (net)
    history: List[tuple] = field(init=False, default_factory=list)

    def __post_init__(self):
        for name in ("e_max", "p_max"):
            v = getattr(self, name)
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise StorageError(f"storage {name} = {v}: must be positive and finite (or None)")
        if not (0 < self.eta <= 1):
            raise StorageError(f"storage eta = {self.eta}: must be in (0, 1]")
        if not (0 <= self.soc_min < self.soc_max <= 1 and self.soc_min <= self.soc0 <= self.soc_max):
            raise StorageError(f"storage SoC limits {self.soc_min} <= {self.soc0} <= {self.soc_max} "
                               f"must lie in [0, 1] in that order")
        self.energy = self.soc0 * self.e_max if self.e_max else 0.0

    @property
    def soc(self) -> float:
        return self.energy / self.e_max if self.e_max else math.nan

    def dispatch(self, p_wind: float, dt: float) -> float:
        """The power [W, + to the grid] delivered over the next dt for the wind power p_wind."""
        p = self.p_mref - p_wind
        if self.p_max is not None:
            p = max(-self.p_max, min(self.p_max, p))
        if self.e_max is not None:
            if p > 0:   # discharge: limited by the energy above soc_min
                p = min(p, max(0.0, (self.energy - self.soc_min * self.e_max) * self.eta / dt))
            else:       # charge: limited by the room below soc_max
                p = max(p, -max(0.0, (self.soc_max * self.e_max - self.energy) / (self.eta * dt)))
        self.energy -= (p / self.eta if p > 0 else p * self.eta) * dt
        self.delivered += p * dt
        self.history.append((p, self.energy))
        return p
