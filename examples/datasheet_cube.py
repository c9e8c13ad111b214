"""The gyroscope that eight real MEMS accelerometer triads emulate, and where it sits.

Eight triads of Safran Colibrys MS1010 accelerometers at the corners of a 5 cm cube,
turning at a constant 1 rad/s and 10 rad/s about (1, 1, 1)/sqrt(3): the emulated
gyroscope's datasheet (errbudget's analytic Allan budget, the paper's 'rotated'
estimator), then its bias instability and angle random walk against the gyroscope
grades of El-Sheimy & Youssef (2020, Table 1) and its drift and Allan floor against the
atomic gyroscopes of the paper's introduction (Shettell & Dumke).

The same array and errors as ``examples/datasheet_cube.toml`` (whose header quotes the
datasheet), so that ``errbudget datasheet examples/datasheet_cube.toml --rates 1,10``
prints the same datasheet. Run from the repository root::

    .venv/bin/python examples/datasheet_cube.py

Accelerometer: "MS1000 - DATASHEET, Single axis analog accelerometer", Colibrys SA
(Safran), 2016/12/30, MS1010 (+-10 g): "In run bias stability 15 ug", "Low Noise:
34 ug/sqrt(Hz)", "Resolution (1Hz) 34 ug rms", "Misalignment 10 mrad", "Residual Scale factor modeling
error 120 ppm", "Long-term Bias repeatability 1.2 mg"; copy at
https://vdocuments.net/ms1000-datasheet-20161230-ms1000-datasheet-colibrysacceleration-safran.html
"""
import numpy as np

import errbudget as eb
from errbudget.experiments.paper import ATOMIC_GYRO_DRIFTS_PER_DAY, ATOMIC_GYRO_LIMIT_PER_DAY, ATOMIC_GYRO_RECORDS
from errbudget.model.sources import PAPER_DRIFT_PER_DAY
from errbudget.report.datasheet import GYRO_GRADES
from errbudget.report.datasheet import grade_of as place
from errbudget.units import from_si

RATES = (1.0, 10.0)  # rad/s, |omega|
DIRECTION = np.ones(3) / np.sqrt(3.0)
SIDE = 0.05  # m, side of the cube
DT = 0.01  # s, an assumed 100 Hz sampling of the MS1000's analog output

def main():
    array = eb.Array.cube(radius=SIDE * np.sqrt(3.0) / 2.0)  # errbudget's cube: circumradius s sqrt(3)/2
    errors = eb.SensorErrors(
        noise_density="34 ug/sqrt(Hz)", noise_convention="asd_one_sided",  # one-sided ASD: N = 24 ug/sqrt(Hz)
        bias_instability=eb.BiasInstability("15 ug", tau_min="1 s", tau_max="1e7 s"),  # flat over the search
        bias_repeatability="1.2 mg",  # turn-on to turn-on: each element's turn-on bias
        misalignment="10 mrad", scale_factor=1.2e-4,  # the datasheet's, uncalibrated
        gravity=[0.0, 0.0, -9.80665])  # on the Earth: gravity turns in the body frame
    # no bias drift: the datasheet gives no drift rate
    budget = eb.allan_budget(array, errors, rates=RATES, direction=DIRECTION, dt=DT)
    sheets = [budget.datasheet(i) for i in range(len(RATES))]
    print(eb.datasheet_text(budget, sheets, errors))

    # What if these accelerometers drifted like the paper's atomic accelerometers (5.9e-7 m/s^2/day,
    # worst case)? Not an MS1000 figure: it shows the rate ramp the atomic gyroscopes are compared by.
    drifting = eb.SensorErrors(noise_density="34 ug/sqrt(Hz)", noise_convention="asd_one_sided",
                               bias=eb.BiasDrift.per_day(PAPER_DRIFT_PER_DAY))
    # and the same array calibrated: misalignment down to 0.1 mrad, the turn-on bias removed at each start
    calibrated = errors.replace(misalignment="0.1 mrad", turn_on_bias=None)
    cal = eb.allan_budget(array, calibrated, rates=RATES, direction=DIRECTION, dt=DT)
    ramp = eb.allan_budget(array, drifting, rates=RATES, direction=DIRECTION, dt=DT)

    print("Where it sits (gyroscope grades: El-Sheimy & Youssef 2020, Table 1; atomic gyroscopes: the paper's")
    print("introduction)")
    print(f"  {'grade':<11} {'gyroscope drift':<20} {'gyroscope random walk'}")
    for name, dtext, _, rtext, _ in GYRO_GRADES:
        print(f"  {name:<11} {dtext:<20} {rtext}")
    print()
    head = f"  {'':<46}" + "".join(f"{f'|omega| = {w:g} rad/s':<40}" for w in RATES)
    print(head.rstrip())
    rows = []
    rows.append(("validity (first order)", [f"{ds.validity} ({100 * ds.sample_error:.3g} % of |omega|)"
                                            for ds in sheets]))
    bi = [from_si(ds.bias_instability, "deg/h") for ds in sheets]
    arw = [from_si(ds.angle_random_walk, "deg/sqrt(h)") for ds in sheets]
    rows.append(("bias instability B, deg/h", [f"{v:.3g} ({place(v, 2)})" for v in bi]))
    rows.append(("angle random walk, deg/sqrt(h)", [f"{v:.3g} ({place(v, 4)})" for v in arw]))
    rows.append(("drift (rate ramp), rad/s/day", [f"{from_si(ds.rate_ramp, 'rad/s/day'):.3g} (no drift given)"
                                                  for ds in sheets]))
    rows.append(("  if 5.9e-7 m/s^2/day (paper), rad/s/day",
                 [f"{from_si(ramp.datasheet(i).rate_ramp, 'rad/s/day'):.3g}" for i in range(len(RATES))]))
    rows.append(("lowest Allan deviation, rad/s", [f"{ds.sigma_min:.3g} ({ds.minimum_kind}"
                                                   + (f" from {ds.floor_from:.2g} s)" if ds.minimum_kind == "floor"
                                                      else f" at {ds.tau_min:.2g} s)") for ds in sheets]))
    rows.append(("constant (turn-on) bias, deg/h", [f"{from_si(ds.constant_bias, 'deg/h'):.3g}" for ds in sheets]))
    rows.append(("periodic (misalignment x g), deg/h",
                 [f"{from_si(dict((k, a) for k, a, _ in ds.periodic)['misalignment:periodic'], 'deg/h'):.3g}"
                  for ds in sheets]))
    cs = [cal.datasheet(i) for i in range(len(RATES))]
    rows.append(("  calibrated: constant bias, deg/h", [f"{from_si(ds.constant_bias, 'deg/h'):.3g}" for ds in cs]))
    rows.append(("  calibrated: periodic (misalignment), deg/h",
                 [f"{from_si(dict((k, a) for k, a, _ in ds.periodic)['misalignment:periodic'], 'deg/h'):.3g}"
                  for ds in cs]))
    for label, cells in rows:
        print((f"  {label:<46}" + "".join(f"{c:<40}" for c in cells)).rstrip())
    lo, hi = min(ATOMIC_GYRO_DRIFTS_PER_DAY), max(ATOMIC_GYRO_DRIFTS_PER_DAY)
    print()
    print(f"  atomic gyroscopes (paper): bias drifts {lo:g}..{hi:g} rad/s/day, hypothesised limit "
          f"{ATOMIC_GYRO_LIMIT_PER_DAY:g} rad/s/day;")
    print("  surpassed by " + "; ".join(f"{who} ({fig})" for who, fig in ATOMIC_GYRO_RECORDS) + ".")
    best = min(ds.sigma_min for ds in sheets)
    print(f"  The emulated gyroscope's Allan floor ({best:.3g} rad/s at 10 rad/s) is {best / 1e-9:.2g} times")
    print("  1 nrad/s: the MS1010's bias instability, not a drift, limits it. With the paper's atomic drift")
    fast = from_si(ramp.datasheet(len(RATES) - 1).rate_ramp, "rad/s/day")
    print(f"  its rate ramp at {RATES[-1]:g} rad/s, {fast:.3g} rad/s/day, would lie inside the atomic range, "
          f"{fast / ATOMIC_GYRO_LIMIT_PER_DAY:.2g} times the limit.")


if __name__ == "__main__":
    main()
