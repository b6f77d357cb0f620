"""A small FMI 2.0 co-simulation master for the DWT FMU family (fmpy's FMU2Slave underneath).

It runs DwtRig + DwtAero + DwtController wired as family.json's `connections` say, with an optional
whole-step delay on the aero -> controller connection; or DwtLoop alone through the same API, for
comparison. Run it as

    python examples/python/dwt_master.py DIR --velocity 240 --delay-steps 10 --stop 2 --out run.csv
    python examples/python/dwt_master.py DIR --loop --velocity 240 --stop 2 --out loop.csv

where DIR holds the FMUs and family.json (`dwt fmu CASE -o DIR`). From Python:

    m = Master(DIR)                                  # the three FMUs; Master(DIR, loop=True) for DwtLoop
    r = m.run(velocity=240.0, stop=2.0, delay_steps=10, outputs=["point_displacement[1]"])
    r.t, r["point_displacement[1]"]                  # numpy arrays, one sample per communication point

Each FMU is extracted once per Master; every run() instantiates fresh instances and frees them.

The master follows FMI 2.0 §4.2.4: on each instance it reads outputs only after exitInitializationMode
or after a doStep, never after setting an input without a doStep between. The default scheme is Jacobi:
at every t_k read all outputs, set all inputs from them (and flow_velocity), step all. DwtAero and
DwtController publish at the end of a step what they computed from its inputs (a one-step
computational latency, as the DWT's real-time computer) and DwtRig has no feed-through, so this scheme
reproduces DwtLoop, which runs the same timing by default, to round-off; so do fmpy's simulate_ssp and
fmu-manipulation-toolbox's parallel container, which step the same way. Row k of a result is the value
at t_k = k h, read before the step from t_k. run(scheme="sequential") is the container's -sequential
mode (each FMU in turn sets its inputs, steps, gives its outputs), which is conforming too but is a
different loop (the aero and the controller see the rig's motion of the end of the step).

An earlier version read DwtAero's and DwtController's outputs right after setting their inputs at the
same t_k (a Gauss-Seidel pass without doStep), which FMI 2.0 does not allow; it is gone. DwtLoop's
`computational_latency = false` still runs that zero-latency timing inside one FMU.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import tempfile
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

LOOP3 = ["DwtRig", "DwtAero", "DwtController"]  # the order the sequential scheme steps them in


def contract_connections(j: int) -> list[list[str]]:
    """The wiring of the contract for j points, for a directory without family.json."""
    c = []
    for i in range(1, j + 1):
        for kind in ("point_displacement", "point_velocity", "point_acceleration"):
            c.append(["DwtRig", f"{kind}[{i}]", "DwtAero", f"{kind}[{i}]"])
    for i in range(1, j + 1):
        c.append(["DwtAero", f"force_reference[{i}]", "DwtController", f"force_reference[{i}]"])
        c.append(["DwtRig", f"exciter_force[{i}]", "DwtController", f"exciter_force[{i}]"])
        c.append(["DwtController", f"amplifier_voltage[{i}]", "DwtRig", f"amplifier_voltage[{i}]"])
    return c


class Unit:
    """One extracted FMU: its model description and value references by name."""

    def __init__(self, path: Path, unzip_root: Path):
        self.name = path.stem
        self.md = read_model_description(str(path))
        self.unzip = extract(str(path), unzipdir=str(unzip_root / self.name))
        self.vars = {v.name: v for v in self.md.modelVariables}

    def vrs(self, names) -> list[int]:
        return [self.vars[n].valueReference for n in names]

    def causality(self, c: str) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == c]

    def start(self, start: dict | None, instance: str | None = None) -> FMU2Slave:
        """Instantiate, setupExperiment(0), set the start values (by type), enter and exit init."""
        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                        modelIdentifier=self.md.coSimulation.modelIdentifier,
                        instanceName=instance or self.name)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        for name, value in (start or {}).items():
            vr = [self.vars[name].valueReference]
            kind = self.vars[name].type
            if kind == "Real":
                fmu.setReal(vr, [float(value)])
            elif kind in ("Integer", "Enumeration"):
                fmu.setInteger(vr, [int(value)])
            elif kind == "Boolean":
                fmu.setBoolean(vr, [bool(value)])
            else:
                raise ValueError(f"{self.name}.{name}: cannot set a {kind}")
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        return fmu


@dataclass
class Result:
    t: np.ndarray  # N communication points t_k = k h
    y: np.ndarray  # N x len(names)
    names: list[str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.y[:, self.names.index(name)]

    def kind(self, kind: str) -> np.ndarray:
        """Every column "kind[i]" (or "Fmu.kind[i]"), in order of i: N x j."""
        cols = [k for k, n in enumerate(self.names) if n.split(".")[-1].startswith(kind + "[")]
        return self.y[:, cols]


class Master:
    """Co-simulation of the FMUs in DIR: DwtRig + DwtAero + DwtController, or DwtLoop alone."""

    def __init__(self, fmu_dir, loop: bool = False, unzip_root: Path | None = None):
        self.dir = Path(fmu_dir)
        info = self.dir / "family.json"
        self.family = json.loads(info.read_text()) if info.is_file() else {}
        self._tmp = None
        if unzip_root is None:
            self._tmp = tempfile.mkdtemp(prefix="dwt-master-")
            unzip_root = Path(self._tmp)
        names = ["DwtLoop"] if loop else LOOP3
        self.units = [Unit(self.dir / f"{n}.fmu", Path(unzip_root)) for n in names]
        self.index = {u.name: k for k, u in enumerate(self.units)}
        j = len(self.units[0].causality("input")) if not loop else 0
        self.connections = [] if loop else self.family.get("connections") or contract_connections(j)
        self.step = float(self.family.get("step_s", 1e-4))
        # flow_velocity goes to the FMU that takes it (and is not fed by a link)
        fed = {(c[2], c[3]) for c in self.connections}
        self.velocity_unit = next(u.name for u in self.units
                                  if "flow_velocity" in u.vars and (u.name, "flow_velocity") not in fed)

    def close(self):
        if self._tmp:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def resolve(self, name: str) -> tuple[int, str]:
        """'Fmu.var' or 'var' (the first FMU with that output) -> (FMU index, variable)."""
        if "." in name and name.split(".")[0] in self.index:
            fmu, var = name.split(".", 1)
            return self.index[fmu], var
        for k, u in enumerate(self.units):
            if name in u.vars and u.vars[name].causality == "output":
                return k, name
        raise KeyError(f"no FMU of {[u.name for u in self.units]} has an output {name!r}")

    def run(self, velocity: float | Callable[[float], float], stop: float, outputs: list[str],
            delay_steps: int = 0, start: dict | None = None, h: float | None = None,
            scheme: str = "jacobi", jacobi_start: str = "propagate") -> Result:
        """Run from 0 to `stop` at communication step h (default family.json's step_s) and return the
        named outputs at t_k = k h, k < stop / h.

        velocity: m/s, or a function of t (set at every t_k, with the other inputs, before the step).
        delay_steps: the controller gets force_reference of that many exchanges ago (zeros before); for
        DwtLoop, its delay_s = delay_steps x step_s. start: {"DwtLoop": {"delay_s": 1e-3}}.
        scheme: "jacobi" or "sequential" (see the module docstring). jacobi_start: "propagate" (the inputs
        of the first step are the outputs read after initialization, as the container does) or "zeros"
        (every connected input is 0 in the first step, as fmpy's simulate_ssp does).
        """
        if scheme not in ("jacobi", "sequential"):
            raise ValueError(f"unknown scheme {scheme!r} (jacobi or sequential)")
        if jacobi_start not in ("propagate", "zeros"):
            raise ValueError(f"unknown jacobi_start {jacobi_start!r} (propagate or zeros)")
        h = h or self.step
        n = int(round(stop / h))
        units = self.units
        nf = len(units)
        # per FMU, the outputs it must give: link sources first, then recorded ones
        outs = [[] for _ in units]

        def slot(k: int, var: str) -> int:
            if var not in outs[k]:
                outs[k].append(var)
            return outs[k].index(var)

        links = [(self.index[a], slot(self.index[a], av), self.index[b], bv) for a, av, b, bv in self.connections]
        rec = [(k, slot(k, var)) for k, var in map(self.resolve, outputs)]
        start = {name: dict(values) for name, values in (start or {}).items()}
        if "DwtLoop" in self.index:  # DwtLoop delays inside: whole loop steps as its delay_s
            if delay_steps:
                start.setdefault("DwtLoop", {})["delay_s"] = delay_steps * self.step
            delay = {}
        else:
            delay = {(self.index["DwtAero"], self.index["DwtController"]): delay_steps} if delay_steps else {}
        # per destination FMU: its input vrs and where each value comes from (source FMU, slot, delay)
        dst = []
        for k, u in enumerate(units):
            mine = [(a, s, delay.get((a, k), 0), bv) for a, s, b, bv in links if b == k]
            dst.append((u.vrs([m[3] for m in mine]), [(a, s, d) for a, s, d, _ in mine]))
        out_vrs = [u.vrs(o) for u, o in zip(units, outs)]
        hist_len = max([d for _, srcs in dst for _, _, d in srcs], default=0) + 1
        # the exchanged outputs, hist[-1] the latest (zeros before the start)
        hist = deque([[[0.0] * len(o) for o in outs] for _ in range(hist_len)], maxlen=hist_len)
        vk = self.index[self.velocity_unit]
        v_vr = units[vk].vrs(["flow_velocity"])
        v_of = velocity if callable(velocity) else (lambda t, v=float(velocity): v)

        start.setdefault(self.velocity_unit, {}).setdefault("flow_velocity", v_of(0.0))
        fmus = [u.start(start.get(u.name), f"{u.name}-{id(self)}") for u in units]
        get = [f.getReal for f in fmus]
        set_ = [f.setReal for f in fmus]
        step = [f.doStep for f in fmus]
        ramp = callable(velocity)

        def inputs(k: int):  # values of FMU k's linked inputs from the history
            return [hist[-1 - d][a][s] for a, s, d in dst[k][1]]

        y = np.empty((n, len(rec)))
        try:
            cur = [get[k](out_vrs[k]) for k in range(nf)]  # after initialization: allowed
            hist.append(cur if jacobi_start == "propagate" else [[0.0] * len(o) for o in outs])
            for i in range(n):
                t = i * h
                y[i] = [cur[k][s] for k, s in rec]
                if i == n - 1:
                    break
                if ramp:
                    set_[vk](v_vr, [v_of(t)])
                if scheme == "jacobi":  # set all, step all, then read all: no get after a set
                    for k in range(nf):
                        if dst[k][0]:
                            set_[k](dst[k][0], inputs(k))
                    for k in range(nf):
                        step[k](t, h)
                    cur = [get[k](out_vrs[k]) for k in range(nf)]
                    hist.append(cur)
                else:  # sequential: FMU k sees what FMUs before it gave in this very step
                    new = [list(c) for c in hist[-1]]
                    hist.append(new)
                    for k in range(nf):
                        if dst[k][0]:
                            set_[k](dst[k][0], inputs(k))
                        step[k](t, h)
                        new[k] = get[k](out_vrs[k])
                    cur = new
        finally:
            for f in fmus:
                for end in (f.terminate, f.freeInstance):
                    try:
                        end()
                    except Exception:  # a failed run still frees every instance
                        pass
        return Result(np.arange(n) * h, y, list(outputs))


def rel_rms_error(a, b) -> float:
    """RMS(a - b) / RMS(b): the error of signal a against the reference b."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.sqrt(np.mean((a - b) ** 2) / np.mean(b ** 2)))


def default_outputs(m: Master) -> list[str]:
    kinds = ["point_displacement", "force_reference", "exciter_force", "amplifier_voltage"]
    names = [v for u in m.units for v in u.causality("output")]
    return [v for kind in kinds for v in names if v.startswith(kind + "[")]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dir", help="directory with the FMUs and family.json")
    p.add_argument("--velocity", type=float, help="flow velocity, m/s (default 0.95 x the family's controlled-loop flutter speed)")
    p.add_argument("--ramp-rate", type=float, default=0.0, help="ramp the velocity at this rate, m/s^2")
    p.add_argument("--delay-steps", type=int, default=0,
                   help="whole-step delay aero -> controller (with --loop: DwtLoop's delay_s)")
    p.add_argument("--stop", type=float, default=2.0)
    p.add_argument("--scheme", default="jacobi", choices=["jacobi", "sequential"])
    p.add_argument("--loop", action="store_true", help="run DwtLoop alone (the delay goes to its delay_s)")
    p.add_argument("--outputs", nargs="*", help="outputs to record (default: displacements, forces, voltages)")
    p.add_argument("--out", default="run.csv")
    a = p.parse_args(argv)
    with Master(a.dir, loop=a.loop) as m:
        v0 = a.velocity or 0.95 * m.family["controlled_loop_flutter_speed_m_s"]
        vel = (lambda t: v0 + a.ramp_rate * t) if a.ramp_rate else v0
        outputs = a.outputs or default_outputs(m)
        r = m.run(vel, a.stop, outputs, delay_steps=a.delay_steps, scheme=a.scheme)
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s"] + r.names)
        for t, row in zip(r.t, r.y):
            w.writerow([f"{t:.6f}"] + [f"{x:.9e}" for x in row])
    print(f"{a.out}: {len(r.t)} rows x {len(r.names)} outputs, "
          f"max |{r.names[0]}| = {np.max(np.abs(r.y[:, 0])):.3e}")


if __name__ == "__main__":
    main()
