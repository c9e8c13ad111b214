"""
From an accelerometer datasheet to the emulated gyroscope's datasheet and report
================================================================================

Eight triads of Safran Colibrys MS1010 accelerometers at the corners of a 5 cm cube
(``examples/datasheet_cube.toml``, whose header quotes the datasheet: noise 34 ug/sqrt(Hz)
one-sided, in-run bias stability 15 ug, bias repeatability 1.2 mg, misalignment 10 mrad, scale
factor 120 ppm), on the Earth (gravity turns in the body frame). The configuration is written in
datasheet units;
errbudget converts them to SI, gives the gyroscope that the array emulates in gyroscope
datasheet units, and writes the error-budget report.
"""
from pathlib import Path
import tempfile

import errbudget as eb

ROOT = Path(eb.__file__).resolve().parents[1]
cfg = eb.load_config(ROOT / "examples" / "datasheet_cube.toml")
for row in cfg.sensor_inputs():
    print(f"{row['key']:<18} as given {row['given']:<34} SI {row['si_text']} {row['unit']}")

# %%
# The emulated gyroscope
# ----------------------
# The analytic Allan budget of the paper's estimator at 1 and 10 rad/s about (1,1,1)/sqrt(3),
# and its datasheet per axis (IEEE Std 952 figures, the static errors' constant bias and periodic
# terms). Each block says first whether first order holds at its rate: at 1 rad/s it does not.
budget = eb.allan_budget(cfg.array, cfg.errors, rates=(1.0, 10.0), direction=(1, 1, 1), dt=cfg.run["dt"])
sheets = [budget.datasheet(i) for i in range(2)]
print(eb.datasheet_text(budget, sheets, cfg.errors))

# %%
# Its Allan deviation per source, with the gyroscope grades and the atomic gyroscopes' drifts:
from errbudget.report.datasheet import allan_figure

fig = allan_figure(budget, 1, "given", "axis")  # at 10 rad/s, where it is valid

# %%
# The report
# ----------
# ``errbudget report examples/datasheet_cube.toml --out DIR`` writes a self-contained web page,
# Markdown and JSON; here its headline numbers, read from its ``report.json``.
import json

out = Path(tempfile.mkdtemp()) / "cube-report"
files = eb.report(cfg, out, optimise=False)
view = json.loads((out / "report.json").read_text())
print("files:", ", ".join(p.name for p in files))
print(f"total rms error at {view['budget']['rate_rad_s']:.3g} rad/s: {view['budget']['total_rms_rad_s']:.3g} rad/s")
for line in view["verdict"]["lines"]:
    print(f"{line['label']}: {line['text']}")
print(f"linearisation fails below {view['window']['linear_below_rad_s']:.3g} rad/s")
for w in view["warnings"]:
    print(f"warning ({w['kind']}): {w['message'][:110]}...")
