"""The wind plant, a description, or the ANDES grid as a HELICS value federate.

    helics_broker -t tcp -f 2 --local_interface=127.0.0.1 --port=23500 &
    python -m study.federate grid  --port 23500 --case kundur --event load_step --stop 30 --out grid.npz &
    python -m study.federate plant --port 23500 --case kundur --stop 30 --out plant.npz

Roles:
- ``plant``: the wind plant of study/grid (TurbulentWind -> PowerFlowController <->
  WindTurbine [-> GridConverter], aggregated), on hsspfc_cosim's stepping API. Publishes
  ``<prefix>plant/p`` (its active power, pu on 100 MVA, generator sign); subscribes
  ``<prefix>grid/f`` [Hz] and ``<prefix>grid/v`` [pu], the frequency and voltage at its bus.
- ``grid``: the ANDES case with the machine replaced (study/grid/andes_grid.py).
  Publishes ``grid/f``, ``grid/v``; subscribes ``plant/p``. It takes the plant's
  initial power from the initializing mode for its power flow.
- ``description``: any description of the Rust master (a TOML file) on the stepping API:
  ``--pub fmu.var=key`` publishes a variable, ``--sub fmu.input=key`` holds an input at
  the value of a publication, ``--record`` lists signals to save.

Time: every federate has the period H (``--comm-step``) and requests t_k = k H in turn.
A value published at t_k reaches the other federate with its grant of t_(k+1): each side
sees the other's values one communication step late. ``study.grid.coupled.run(...,
delayed=True)`` is the same exchange in one process, and gives the same numbers.

Failures end a federate with a message on stderr and exit status 1, never a hang: a
broker that cannot be reached (within ``--timeout`` seconds), a peer whose values stop
arriving (it died or left: the step is granted with no new value), a time request not
granted within ``--timeout`` seconds (a watchdog ends the process with status 3).

Across machines: start the broker on one host with ``--local_interface=0.0.0.0`` (or
that host's address) and a fixed ``--port``; give every federate ``--broker-address
<host>`` and ``--port``, and ``--local-interface <its own address>`` so the broker can
reach it back; open the broker's port and the federates' ports (``--local-port``) in
the firewalls. All federates must use the same ``--comm-step``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import threading
import time
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"


class FederationError(RuntimeError):
    """A federation that cannot go on, with the reason."""


class Watchdog:
    """Ends the process (status 3) when a blocking HELICS call takes longer than `limit`."""

    def __init__(self, limit: float, name: str):
        self.limit, self.name = limit, name
        self._deadline: Optional[float] = None
        self._what = ""
        self._lock = threading.Lock()
        threading.Thread(target=self._watch, daemon=True).start()

    def arm(self, what: str) -> None:
        with self._lock:
            self._deadline, self._what = time.monotonic() + self.limit, what

    def disarm(self) -> None:
        with self._lock:
            self._deadline = None

    def _watch(self) -> None:
        while True:
            time.sleep(0.2)
            with self._lock:
                late = self._deadline is not None and time.monotonic() > self._deadline
                what = self._what
            if late:
                sys.stderr.write(f"federate {self.name}: {what} did not complete within {self.limit} s "
                                 f"(a federate or the broker is gone); giving up\n")
                sys.stderr.flush()
                os._exit(3)


class Federate:
    """A HELICS value federate on a TCP core, with its publications and subscriptions."""

    def __init__(self, name: str, args, pubs: Sequence[str], subs: Dict[str, float]):
        import helics as h

        self.h, self.name, self.H = h, name, float(args.comm_step)
        self.dog = Watchdog(float(args.timeout), name)
        fi = h.helicsCreateFederateInfo()
        h.helicsFederateInfoSetCoreTypeFromString(fi, "tcp")
        init = [f"--federates=1", f"--broker_address=tcp://{args.broker_address}",
                f"--brokerport={args.port}", f"--timeout={int(float(args.timeout) * 1000)}ms",
                f"--tick={int(max(0.2, float(args.timeout) / 4) * 1000)}ms"]
        if args.local_interface:
            init.append(f"--local_interface={args.local_interface}")
        if args.local_port:
            init.append(f"--localport={args.local_port}")
        h.helicsFederateInfoSetCoreInitString(fi, " ".join(init))
        h.helicsFederateInfoSetTimeProperty(fi, h.HELICS_PROPERTY_TIME_PERIOD, self.H)
        h.helicsFederateInfoSetFlagOption(fi, h.HELICS_FLAG_UNINTERRUPTIBLE, True)
        h.helicsFederateInfoSetFlagOption(fi, h.HELICS_FLAG_TERMINATE_ON_ERROR, True)
        self.dog.arm(f"connecting to the broker at tcp://{args.broker_address}:{args.port}")
        try:
            self.fed = h.helicsCreateValueFederate(name, fi)
        except h.HelicsException as e:
            raise FederationError(f"cannot join the HELICS broker at tcp://{args.broker_address}:{args.port} "
                                  f"(is helics_broker running there?): {e}") from None
        finally:
            self.dog.disarm()
        prefix = args.prefix
        self.pubs = {k: h.helicsFederateRegisterGlobalTypePublication(self.fed, prefix + k, "double", "")
                     for k in pubs}
        self.subs = {}
        for k, default in subs.items():
            s = h.helicsFederateRegisterSubscription(self.fed, prefix + k, "")
            h.helicsInputSetDefaultDouble(s, float(default))
            self.subs[k] = s

    def _call(self, what, fn, *a):
        self.dog.arm(what)
        try:
            return fn(*a)
        except self.h.HelicsException as e:
            raise FederationError(f"{what}: {e}") from None
        finally:
            self.dog.disarm()

    def initializing(self) -> None:
        self._call("entering initializing mode", self.h.helicsFederateEnterInitializingMode, self.fed)

    def executing(self) -> None:
        self._call("entering executing mode (waiting for the other federates)",
                   self.h.helicsFederateEnterExecutingMode, self.fed)

    def publish(self, key: str, value: float) -> None:
        self._call(f"publishing {key}", self.h.helicsPublicationPublishDouble, self.pubs[key], float(value))

    def get(self, key: str) -> float:
        return float(self.h.helicsInputGetDouble(self.subs[key]))

    def advance(self, t: float, expect: Sequence[str]) -> None:
        """Request t; refuse a grant of another time or without a new value of `expect`
        (the peer that publishes it has stopped)."""
        granted = self._call(f"the time request of t = {t:g} s", self.h.helicsFederateRequestTime, self.fed, t)
        if abs(granted - t) > 1e-9 * max(1.0, t):
            raise FederationError(f"asked for t = {t:g} s, granted {granted:g} s: the federation ended "
                                  f"(another federate left or died)")
        stale = [k for k in expect if not self.h.helicsInputIsUpdated(self.subs[k])]
        if stale:
            raise FederationError(f"no new value of {', '.join(stale)} for t = {t:g} s: the federate "
                                  f"publishing it has stopped (died or left the federation)")

    def close(self) -> None:
        h = self.h
        try:
            h.helicsFederateDisconnect(self.fed)
            h.helicsFederateFree(self.fed)
        except h.HelicsException:
            pass
        h.helicsCloseLibrary()


def _scenario(args):
    from study.grid.coupled import Scenario

    return Scenario(case=args.case, event=args.event, plant="wind", stop=float(args.stop),
                    comm_step=float(args.comm_step), support=args.support, v_hub=float(args.v_hub),
                    i_ref=float(args.i_ref), seed=int(args.seed))


def _steps(args) -> int:
    n = int(round(float(args.stop) / float(args.comm_step)))
    if n < 1 or abs(n * float(args.comm_step) - float(args.stop)) > 1e-9 * float(args.stop):
        raise FederationError(f"--stop {args.stop} is not a whole number of --comm-step {args.comm_step}")
    return n


def run_plant(args) -> Dict[str, np.ndarray]:
    from study.grid.andes_grid import case as get_case
    from study.grid.coupled import make_plant

    s = _scenario(args)
    f_n = get_case(s.case).f_n
    n, H = _steps(args), float(args.comm_step)
    plant = make_plant(s, Path(args.fmu_dir))
    fed = Federate(args.name or "plant", args, ["plant/p"], {"grid/f": f_n, "grid/v": 1.0})
    rows: Dict[str, List[float]] = {"time": [], "p_plant": [], "f_used": [], "v_used": []}
    try:
        fed.initializing()
        fed.publish("plant/p", plant.p_pu())
        fed.executing()
        print(f"federate {fed.name}: executing", flush=True)
        for k in range(n + 1):
            t = k * H
            if k == 0:
                f, v = f_n, 1.0
            else:
                fed.advance(t, ["grid/f", "grid/v"])
                f, v = fed.get("grid/f"), fed.get("grid/v")
            p = plant.p_pu()
            for key, x in zip(rows, (t, p, f, v)):
                rows[key].append(x)
            fed.publish("plant/p", p)
            if k == n:
                break
            plant.exchange(f, v)
            plant.step_until((k + 1) * H)
    finally:
        fed.close()
    out = {k: np.asarray(x) for k, x in rows.items()}
    for k, x in plant.close().items():
        out["fine." + k] = x
    return out


def run_grid(args) -> Dict[str, np.ndarray]:
    from study.grid.andes_grid import Grid, case as get_case
    from study.grid.coupled import buses_of

    s = _scenario(args)
    c = get_case(s.case)
    buses = buses_of(s)
    n, H = _steps(args), float(args.comm_step)
    fed = Federate(args.name or "grid", args, ["grid/f", "grid/v"], {"plant/p": math.nan})
    rows: Dict[str, List[float]] = {"time": [], "f_coi": [], "f_bus": [], "v_bus": [], "p_used": []}
    try:
        fed.initializing()
        fed.executing()
        print(f"federate {fed.name}: executing", flush=True)
        p0 = fed.get("plant/p")
        if not math.isfinite(p0):
            raise FederationError("no initial power from the plant federate (it publishes plant/p in "
                                  "initializing mode)")
        grid = Grid(c, replace=buses, event=s.event, t_event=s.t_event, comm_step=H)
        grid.build([p0])
        bus = buses[0]
        for k in range(n + 1):
            t = k * H
            if k == 0:
                p = p0
            else:
                fed.advance(t, ["plant/p"])
                p = fed.get("plant/p")
            m = grid.measure()
            for key, x in zip(rows, (t, m["f_coi"], m[f"f_bus{bus}"], m[f"v_bus{bus}"], p)):
                rows[key].append(x)
            fed.publish("grid/f", m[f"f_bus{bus}"])
            fed.publish("grid/v", m[f"v_bus{bus}"])
            if k == n:
                break
            grid.set_plant([p])
            grid.advance((k + 1) * H)
    finally:
        fed.close()
    return {k: np.asarray(x) for k, x in rows.items()}


def run_description(args) -> Dict[str, np.ndarray]:
    import hsspfc_cosim

    def pairs(items, what):
        out = []
        for item in items or []:
            if "=" not in item:
                raise FederationError(f"--{what} {item!r}: write <fmu>.<variable>=<key>")
            out.append(tuple(item.split("=", 1)))
        return out

    pubs, subs = pairs(args.pub, "pub"), pairs(args.sub, "sub")
    sim = hsspfc_cosim.Simulator(args.description)
    sim.initialize(stop=float(args.stop))
    n, H = _steps(args), float(args.comm_step)
    fed = Federate(args.name or Path(args.description).stem, args, [k for _, k in pubs],
                   {k: math.nan for _, k in subs})
    try:
        fed.initializing()
        for var, key in pubs:
            fed.publish(key, float(sim.get(var)))
        fed.executing()
        for k in range(n + 1):
            if k > 0:
                fed.advance(k * H, [key for _, key in subs])
                for var, key in subs:
                    sim.set(var, fed.get(key))
            for var, key in pubs:
                fed.publish(key, float(sim.get(var)))
            if k == n:
                break
            sim.step_until((k + 1) * H)
    finally:
        fed.close()
    return {k: np.asarray(v) for k, v in sim.terminate().items()}


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m study.federate", description=__doc__.split("\n\n")[0])
    ap.add_argument("role", choices=("plant", "grid", "description"))
    ap.add_argument("description", nargs="?", help="the description file (role description)")
    ap.add_argument("--name", help="the federate's name (default: the role)")
    ap.add_argument("--broker-address", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=23500, help="the broker's port")
    ap.add_argument("--local-interface", help="this federate's address, for a broker on another machine")
    ap.add_argument("--local-port", type=int, help="this federate's receive port")
    ap.add_argument("--prefix", default="", help="prefix of the publication keys")
    ap.add_argument("--timeout", type=float, default=30.0,
                    help="s to wait for the broker and for each time grant before giving up")
    ap.add_argument("--comm-step", type=float, default=0.1, help="s, the exchange period H")
    ap.add_argument("--stop", type=float, default=30.0)
    ap.add_argument("--case", default="kundur")
    ap.add_argument("--event", default="load_step")
    ap.add_argument("--support", action="store_true", help="the plant's frequency support on")
    ap.add_argument("--v-hub", type=float, default=10.0)
    ap.add_argument("--i-ref", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fmu-dir", default=str(FMU_DIR))
    ap.add_argument("--pub", action="append", help="<fmu>.<variable>=<key> (role description)")
    ap.add_argument("--sub", action="append", help="<fmu>.<input>=<key> (role description)")
    ap.add_argument("--out", help="save the federate's record here (.npz)")
    args = ap.parse_args(argv)
    if args.role == "description" and not args.description:
        ap.error("the role description needs a description file")
    name = args.name or args.role
    try:
        rows = {"plant": run_plant, "grid": run_grid, "description": run_description}[args.role](args)
    except (FederationError, ValueError, RuntimeError) as e:
        sys.stderr.write(f"federate {name}: {e}\n")
        return 1
    if args.out:
        np.savez(args.out, **rows)
    print(f"federate {name}: done, {len(rows['time'])} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
