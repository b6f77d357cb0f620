"""The paper's Fig. 16 check through the FMU: sweep one amplifier, record every exciter force, and
compare the estimated FRF force_i / voltage with the independent numpy reference.

* Input: a linear chirp 5 → 100 Hz over 4 s, 1 V, sampled at t_k = k h and held over each
  communication step (the FMU's zero-order hold), then zeros. The tail is chosen from the
  reference's coupled poles: ln(1e7)/σ_min with σ_min = min −Re λ, so every free oscillation has
  decayed below 1e-7 of its start when the record ends (σ_min = 2.5 1/s → 6.5 s for the paper
  plate, whose ζ = 0.02 first mode the exciters' back-EMF damps to ζ = 0.07; 5.1 1/s → 3.5 s for
  the experimental plate). The test also checks the recorded forces did die out.
* Estimate: DFT(force_i)/DFT(voltage) evaluated directly at 5, 10, 20, 50, 100 Hz (a plain sum
  Σ x[k] e^{−iωkh}, not FFT bins). For an LTI system started at rest whose response has decayed,
  this ratio is exactly the sampled FRF H_d(e^{iωh}) = C (zI − A_d)⁻¹ B_d at any frequency.
* Reference: RigReference.sampled_frf, the exact ZOH-sampled response of our own model (see
  dwt_reference.py for why not the first-order correction).
* Communication steps: the paper plate runs at h = 1e-4 s = internal_step_s (one internal step
  per doStep, as `dwt demo` does); the experimental plate at h = 5e-4 s = 5 internal steps, which
  exercises the FMU's lifted n-step map and still samples 100 Hz twenty times per period. The
  Python loop costs about 10 µs per step, so the two records (105 000 and 15 000 steps) take
  about 1.5 s together.

Criterion, for EVERY exciter's force (cross-coupling included): |amplitude ratio − 1| ≤ 1 % and
|phase difference| ≤ 1°. Only a force at a deep notch (|H_ref| < 0.1 % of the largest force at
that frequency, 60 dB down, where amplitude and phase of a near-zero are ill defined) would be
compared by |H_fmu − H_ref| ≤ 1 % of that largest force instead. None of the listed frequencies
sits on such a notch for these two cases: the smallest forces are the cross-coupling force[4] of
the paper plate at 50 Hz, 0.129 N/V against 13.65 N/V on the driven exciter (0.9 %), and force[1]
of the experimental plate at 100 Hz, 0.178 against 3.25 N/V (5.5 %); both get the full 1 %/1° check.
The report at the end of the run lists any entry that took the notch rule.

On top of the 1 %/1° criterion of the paper's figure, an exactness check at 0.01 %/0.01°: both
sides compute the exact ZOH-sampled response, so they agree to rounding (measured about 1e-7 %),
while 1 % alone is loose enough to let a 1 % error in one coil resistance through (tried: it moves
the forces by at most 0.98 % and 0.26°).
"""

import math
import time

import numpy as np
import pytest

from conftest import report
from dwt_reference import OUTPUT_KINDS, chirp, dft_at

FREQS_HZ = [5.0, 10.0, 20.0, 50.0, 100.0]
NOTCH = 1e-3  # |H_ref| below this fraction of the largest force at that frequency: a deep notch


def tail_for(r) -> float:
    return math.ceil(math.log(1e7) / r.slowest_decay_rate() * 2) / 2  # up to the next 0.5 s


CONFIGS = [
    pytest.param("paper-plate", 1, 1e-4, id="paper-plate-drive1-h1e-4"),
    pytest.param("experimental-plate", 2, 5e-4, id="experimental-plate-drive2-h5e-4"),
]


@pytest.mark.parametrize("case, drive, h", CONFIGS)
def test_sweep_frf_matches_reference(case, drive, h, rig, reference):
    r = reference(case)
    inst = rig(case, name=f"sweep-{case}")
    j = inst.j
    assert j == r.n_exciters
    assert h / r.internal_step_s == round(h / r.internal_step_s)
    inst.initialize()

    tail = tail_for(r)
    u = chirp(1.0, 5.0, 100.0, 4.0, tail, h)
    U = np.zeros((len(u), j))
    U[:, drive - 1] = u
    outputs = [vr for kind in OUTPUT_KINDS for vr in inst.vrs(kind)]
    t0 = time.perf_counter()
    Y = inst.run(U, h, outputs)
    wall = time.perf_counter() - t0
    blocks = {kind: Y[:, b * j : (b + 1) * j] for b, kind in enumerate(OUTPUT_KINDS)}
    force = blocks["exciter_force"]

    # The record is long enough: the forces have died out by its end.
    peak = np.max(np.abs(force))
    assert peak > 1.0
    assert np.max(np.abs(force[-int(0.05 / h) :])) < 1e-6 * peak, "tail too short for the response to decay"

    lines = []
    worst_amp, worst_ph = 0.0, 0.0
    notches = []
    for f in FREQS_HZ:
        Uf = dft_at(u, f, h)
        H_fmu = {kind: dft_at(blocks[kind], f, h) / Uf for kind in OUTPUT_KINDS}
        H_ref = {kind: v[:, drive - 1] for kind, v in r.sampled_frf(f, h).items()}
        hf, hr = H_fmu["exciter_force"], H_ref["exciter_force"]
        scale = np.max(np.abs(hr))
        amp = []
        ph = []
        for i in range(j):
            if abs(hr[i]) < NOTCH * scale:
                notches.append((f, i + 1, abs(hr[i])))
                assert abs(hf[i] - hr[i]) <= 0.01 * scale, (case, f, i + 1, hf[i], hr[i])
                continue
            ratio = hf[i] / hr[i]
            amp.append(abs(abs(ratio) - 1) * 100)
            ph.append(abs(math.degrees(np.angle(ratio))))
            assert abs(abs(ratio) - 1) <= 0.01, f"{case} {f} Hz force[{i + 1}]: |H| {abs(hf[i]):.6g} vs {abs(hr[i]):.6g} N/V"
            assert abs(math.degrees(np.angle(ratio))) <= 1.0, f"{case} {f} Hz force[{i + 1}]: phase off by {math.degrees(np.angle(ratio)):.4g}°"
            assert abs(abs(ratio) - 1) <= 1e-4 and abs(math.degrees(np.angle(ratio))) <= 0.01, (
                f"{case} {f} Hz force[{i + 1}]: within the paper's 1 %/1° but not exact: "
                f"{(abs(ratio) - 1) * 100:.3g} %, {math.degrees(np.angle(ratio)):.3g}°"
            )
        worst_amp, worst_ph = max(worst_amp, max(amp)), max(worst_ph, max(ph))
        lines.append(
            f"  {f:5.0f} Hz  |f/V| = " + ", ".join(f"{abs(x):.4g}" for x in hr)
            + f" N/V;  max amp err {max(amp):.2e} %, max phase err {max(ph):.2e} deg"
        )
        # The other outputs come along for free: the same sweep checks the whole output map.
        for kind in OUTPUT_KINDS:
            err = np.max(np.abs(H_fmu[kind] - H_ref[kind])) / np.max(np.abs(H_ref[kind]))
            assert err < 1e-3, (case, f, kind, err)

    report(
        f"FRF {case}, amplifier {drive}, h = {h:g} s, {len(u)} steps ({4.0} s chirp + {tail} s tail) in {wall:.2f} s: "
        f"max amplitude error {worst_amp:.2e} %, max phase error {worst_ph:.2e} deg over all {j} forces"
        + (f"; notch rule used for {notches}" if notches else "; no force at a deep notch")
    )
    for line in lines:
        report(line)


@pytest.mark.parametrize("case", ["paper-plate", "experimental-plate"])
def test_long_communication_steps(case, rig, reference):
    """One doStep of n internal steps (the FMU's lifted map, up to 10 000 steps at once) lands
    where the exact step response is, for every output."""
    r = reference(case)
    inst = rig(case)
    inst.initialize()
    outs = [vr for kind in OUTPUT_KINDS for vr in inst.vrs(kind)]
    volts = np.eye(r.n_exciters)[-1]
    inst.set(**{f"amplifier_voltage[{r.n_exciters}]": 1.0})
    # Scale of each output over the run (at t = 0.7 ms the displacement is still ~1e-8 m, and
    # both sides carry rounding of the full response's size).
    scale = {k: np.max(np.abs(v)) for k, v in r.step_response(np.linspace(0, 0.8, 4001), volts).items()}
    t = 0.0
    for h in (7e-4, 0.01, 0.2, 0.5):  # n = 7, 100, 2000, 5000 internal steps
        inst.fmu.doStep(t, h)
        t += h
        y = np.array(inst.fmu.getReal(outs))
        want = r.step_response(np.array([t]), volts)
        for b, kind in enumerate(OUTPUT_KINDS):
            got = y[b * r.n_exciters : (b + 1) * r.n_exciters]
            w = want[kind][0]
            # measured: up to 1.3e-9 (paper-plate velocity); rounding of a badly scaled state
            assert np.max(np.abs(got - w)) <= 1e-8 * scale[kind], (case, h, kind)
