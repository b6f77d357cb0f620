"""Couple ModalPlate.fmu (pythonfmu) with DwtAero.fmu by ideal force actuation and find the flutter speed.

    /work/venv/bin/python examples/python/couple_plate_aero.py FAMILY_DIR [--run-s 2] [--rel-tol 2e-3]

FAMILY_DIR is a family written by `dwt fmu` (DwtAero.fmu, modal_points.json, family.json). The plate
FMU is built from the family's modal_points.json. At every communication point t_k (h = step_s):
read the plate's U, U', U'' and DwtAero's force_reference, set U, U', U'' on DwtAero and the force as
the plate's point_force (held over the step), doStep both. DwtAero publishes at the end of a step what it
computed from the step's inputs (a one-step latency), so this is DwtLoop's ideal loop with its default
timing (no exciters, no delay, computational latency of one step h).

The plate starts from DwtLoop's pluck (1 mm). The growth rate is the slope of the log-RMS envelope
of the point displacements after skip_s; the flutter speed is where it crosses zero (regula falsi, Illinois).
Prints the speed found and family.json's ideal_loop_flutter_speed_m_s (eigenvalues of the Rust
linear loop) for comparison.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

PLUCK_M = 1e-3  # DwtLoop's default disturbance_m
KINDS = ("point_displacement", "point_velocity", "point_acceleration")


class Slave:
    """An FMU2Slave addressed by variable names; start() (re)initialises it for another run."""

    def __init__(self, path: Path, name: str):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.unzip = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.used = False

    def vrs(self, kind: str, count: int) -> list[int]:
        return [self.vr[f"{kind}[{i + 1}]"] for i in range(count)]

    def start(self, params: dict[str, float]):
        if self.used:
            self.fmu.reset()
        self.used = True
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if params:
            self.fmu.setReal([self.vr[k] for k in params], list(params.values()))
        self.fmu.exitInitializationMode()

    def free(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()
        shutil.rmtree(self.unzip, ignore_errors=True)


class PlateAero:
    """The ideal loop: ModalPlate's outputs into DwtAero, DwtAero's force_reference into ModalPlate."""

    def __init__(self, plate_fmu: Path, aero_fmu: Path, family: dict, h: float | None = None):
        self.j = len(family["points"])
        self.h = float(h or family["step_s"])
        self.density = float(family["density_kg_m3"])
        self.plate = Slave(plate_fmu, "plate")
        self.aero = Slave(aero_fmu, "aero")
        self.plate_out = [vr for kind in KINDS for vr in self.plate.vrs(kind, self.j)]
        self.plate_in = self.plate.vrs("point_force", self.j)
        self.aero_in = [vr for kind in KINDS for vr in self.aero.vrs(kind, self.j)]
        self.aero_out = self.aero.vrs("force_reference", self.j)
        self.steps = 0  # communication steps taken over all runs (for the overhead measurement)

    def run(self, velocity: float, run_s: float, pluck_m: float = PLUCK_M) -> np.ndarray:
        """Point displacements at t_k = k h, k = 0..n (rows), after the pluck at this flow velocity."""
        self.plate.start({"pluck_displacement_m": pluck_m})
        self.aero.start({"density": self.density})
        self.aero.fmu.setReal([self.aero.vr["flow_velocity"]], [velocity])
        n, h, j = int(round(run_s / self.h)), self.h, self.j
        pget, pset, pstep = self.plate.fmu.getReal, self.plate.fmu.setReal, self.plate.fmu.doStep
        aget, aset, astep = self.aero.fmu.getReal, self.aero.fmu.setReal, self.aero.fmu.doStep
        pout, pin, ain, aout = self.plate_out, self.plate_in, self.aero_in, self.aero_out
        disp = np.empty((n + 1, j))
        for k in range(n):
            y = pget(pout)  # U, U', U'' at t_k (none depends on the force being set now)
            f = aget(aout)  # force_reference(t_k): what DwtAero published at the end of its last step
            aset(ain, y)  # read before this set: FMI 2.0 allows no get after a set without a doStep
            pset(pin, f)  # held by the plate over [t_k, t_k + h)
            pstep(k * h, h)
            astep(k * h, h)
            disp[k] = y[:j]
        disp[n] = pget(pout)[:j]
        self.steps += n
        return disp

    def growth_rate(self, velocity: float, run_s: float, skip_s: float) -> float:
        return growth_rate(self.run(velocity, run_s), self.h, skip_s)

    def free(self):
        self.plate.free()
        self.aero.free()


def dominant_period(x: np.ndarray, h: float) -> float | None:
    """Mean period between upward zero crossings (linearly interpolated) of one signal, or None."""
    s = x - x.mean()
    k = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    if len(k) < 3:
        return None
    t = (k + s[k] / (s[k] - s[k + 1])) * h
    return (t[-1] - t[0]) / (len(t) - 1)


def envelope(disp: np.ndarray, h: float, skip_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(window centre times, ln RMS over the points) after skip_s. Each window is one period of the
    dominant oscillation (measured from the signal), so that a single mode's envelope has no ripple."""
    k0 = int(round(skip_s / h))
    x = disp[k0:]
    main = int(np.argmax((x**2).sum(axis=0)))
    period = dominant_period(x[:, main], h)
    w = max(2, int(round((period or 0.05) / h)))
    nw = len(x) // w
    ms = (x[: nw * w] ** 2).reshape(nw, w * x.shape[1]).mean(axis=1)
    t = skip_s + (np.arange(nw) + 0.5) * w * h
    return t, 0.5 * np.log(np.maximum(ms, np.finfo(float).tiny))


def growth_rate(disp: np.ndarray, h: float, skip_s: float = 0.3) -> float:
    """Least-squares slope (1/s) of the log-RMS envelope after skip_s."""
    t, ln_rms = envelope(disp, h, skip_s)
    if len(t) < 3:
        raise ValueError(f"only {len(t)} envelope windows after {skip_s} s: run longer")
    return float(np.polyfit(t, ln_rms, 1)[0])


def zero_of(rate, guess: float, rel_tol: float = 2e-3) -> tuple[float, list[tuple[float, float]]]:
    """Velocity where rate(v) crosses zero: bracket [0.9, 1.1] x guess (widened up to 6 times), then the
    Illinois variant of regula falsi (the growth rate is smooth and nearly linear in v there, so it needs
    about half the runs of plain bisection) until the bracket is narrower than rel_tol or two successive
    estimates agree to rel_tol / 20. Returns (speed, [(v, rate), ...] tried)."""
    tried = []

    def r(v):
        tried.append((v, rate(v)))
        return tried[-1][1]

    lo, hi = 0.9 * guess, 1.1 * guess
    r_lo, r_hi = r(lo), r(hi)
    for _ in range(6):
        if r_lo < 0 < r_hi:
            break
        if r_lo >= 0:
            hi, r_hi = lo, r_lo
            lo *= 0.9
            r_lo = r(lo)
        else:
            lo, r_lo = hi, r_hi
            hi *= 1.1
            r_hi = r(hi)
    if not r_lo < 0 < r_hi:
        raise RuntimeError(f"no growth-rate sign change near {guess} m/s: tried {tried}")
    # settled when the bracket is narrower than rel_tol or two estimates agree to rel_tol / 20
    def settled(v, v_new, lo, hi):
        return hi - lo <= rel_tol * hi or (v is not None and abs(v_new - v) <= rel_tol / 20 * v_new)

    return illinois(r, lo, r_lo, hi, r_hi, settled, 40), tried


def illinois(r, lo: float, r_lo: float, hi: float, r_hi: float, settled, runs: int) -> float:
    """The zero of r in the bracket r(lo) = r_lo < 0 < r_hi = r(hi) by the Illinois variant of regula
    falsi: an end kept twice running has its rate halved, so the bracket closes from both sides.
    settled(v_last, v_new, lo, hi) ends it (v_last is None before the first evaluation); at most `runs`
    evaluations of r, after which the bracket's estimate is returned."""
    v, side = None, 0
    for _ in range(runs):
        v_new = (lo * r_hi - hi * r_lo) / (r_hi - r_lo)
        if settled(v, v_new, lo, hi):
            return v_new
        v = v_new
        rv = r(v)
        if rv < 0:
            lo, r_lo = v, rv
            r_hi = r_hi / 2 if side == -1 else r_hi
            side = -1
        else:
            hi, r_hi = v, rv
            r_lo = r_lo / 2 if side == 1 else r_lo
            side = 1
    return (lo * r_hi - hi * r_lo) / (r_hi - r_lo)


def flutter_speed(family_dir: Path, run_s: float = 2.0, skip_s: float = 0.3, rel_tol: float = 2e-3,
                  step_s: float | None = None, workdir: Path | None = None) -> dict:
    """Build the plate for the family, couple it with the family's DwtAero and find the flutter speed.
    The bracket starts around the p-k reference speed, not the loop speed it is compared with.
    step_s: run the loop at this step instead of the family's (the plate is built with it as internal
    step; DwtAero takes any step), to see how the sampled loop converges as the step shrinks."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from build_modal_plate import build

    family_dir = Path(family_dir)
    family = json.loads((family_dir / "family.json").read_text())
    tmp = Path(workdir or tempfile.mkdtemp(prefix="couple-plate-"))
    points = json.loads((family_dir / "modal_points.json").read_text())
    if step_s is not None:
        points["step_s"] = step_s
    (tmp / "modal_points.json").write_text(json.dumps(points))
    plate_fmu = build(tmp / "modal_points.json", tmp)
    loop = PlateAero(plate_fmu, family_dir / "DwtAero.fmu", family, h=points["step_s"])
    try:
        t0 = time.process_time()
        speed, tried = zero_of(lambda v: loop.growth_rate(v, run_s, skip_s),
                              family["reference_flutter_speed_m_s"], rel_tol)
        cpu = time.process_time() - t0
    finally:
        loop.free()
    return {"speed_m_s": speed, "tried": tried, "runs": len(tried), "cpu_s": cpu,
            "cpu_us_per_step": 1e6 * cpu / max(loop.steps, 1), "h": loop.h,
            "ideal_loop_flutter_speed_m_s": family["ideal_loop_flutter_speed_m_s"]}


def main(argv=None):
    p = argparse.ArgumentParser(description="flutter speed of ModalPlate.fmu + DwtAero.fmu (ideal loop)")
    p.add_argument("family_dir", type=Path)
    p.add_argument("--run-s", type=float, default=2.0, help="simulated time per run (s)")
    p.add_argument("--skip-s", type=float, default=0.3, help="transient skipped by the envelope fit (s)")
    p.add_argument("--rel-tol", type=float, default=2e-3, help="relative bracket width to stop at")
    p.add_argument("--step-s", type=float, default=None, help="loop step (default: the family's step_s)")
    a = p.parse_args(argv)
    res = flutter_speed(a.family_dir, a.run_s, a.skip_s, a.rel_tol, a.step_s)
    ref = res["ideal_loop_flutter_speed_m_s"]
    for v, r in res["tried"]:
        print(f"  V = {v:9.4f} m/s   growth rate {r:+.4f} 1/s")
    print(f"flutter speed (ModalPlate.fmu + DwtAero.fmu, time domain): {res['speed_m_s']:.4f} m/s")
    print(f"family.json ideal_loop_flutter_speed_m_s:                  {ref:.4f} m/s")
    print(f"relative difference {res['speed_m_s'] / ref - 1:+.3%}; {res['runs']} runs, "
          f"{res['cpu_s']:.1f} s CPU, {res['cpu_us_per_step']:.1f} us per communication step at h = {res['h']:g} s")


if __name__ == "__main__":
    main(sys.argv[1:])
