"""
Reproducing the paper
=====================

``make paper`` (``errbudget paper all``) reproduces every figure and stated number of Shettell
and Dumke into ``reports/paper``: about 50 s on two cores, the calls of all parts on a local
Dask cluster. Its quick form (``--quick``: shorter runs, fewer members) takes a few seconds and
is what this page runs; the full results are the committed ``reports/paper`` files, read at the
end.
"""
import csv
from pathlib import Path
import subprocess
import sys
import tempfile

import errbudget as eb


def table(path, n=8):
    """The first rows of a reproduction table: the quantity, the paper's value, ours."""
    text = Path(path).read_text().splitlines()
    header = text[2][2:].split(",")  # the third comment line names the columns
    rows = list(csv.DictReader([ln for ln in text if not ln.startswith("# ")], fieldnames=header))
    for r in rows[:n]:
        ours = r["mc"] or r["analytic"]
        print(f"{r['quantity'][:70]:<70} paper {r['paper_low']:>9}  ours {float(ours):>10.4g} {r['unit']}")


out = Path(tempfile.mkdtemp()) / "paper-quick"
cmd = [sys.executable, "-m", "errbudget", "paper", "all", "--quick", "--serial", "--out", str(out)]
print("$ errbudget paper all --quick --serial --out", out.name)
res = subprocess.run(cmd, capture_output=True, text=True, check=True)
print("\n".join(res.stdout.splitlines()[-6:]))

# %%
# The reproduction table of the quick run: one row per number the paper states, beside ours.
table(out / "reproduction.csv")

# %%
# The full reproduction
# ---------------------
# ``make paper`` writes the same files at full size; the committed ones are those of the code of
# this version (each records its commit and command in its first lines).
table(Path(eb.__file__).resolve().parents[1] / "reports" / "paper" / "reproduction.csv")
