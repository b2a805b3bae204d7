"""Reading and writing signal files: orthodiff.io against pandas and numpy (run by hand).

Every measurement runs in a fresh interpreter with numpy and pyarrow already imported: the
wall and CPU time (all threads) of the operation alone, and the peak resident memory of that
process (``VmHWM``) with the part the operation added on top of the imports and the data.
The input is a two-column record ``t, y`` (what ``orthodiff differentiate`` reads); the
output three columns ``time, signal, estimate`` (what it writes).  The last row is
``orthodiff differentiate in.csv -o out.csv`` end to end (imports included).

    python benchmarks/bench_io.py                 # 1e6 rows
    python benchmarks/bench_io.py --rows 1e7      # the issue's target: < 5 s, < 1 GB end to end
    python benchmarks/bench_io.py --only read     # a subset (read, write, cli)
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

_PRELUDE = """
import json, sys, time
import numpy as np
try:  # imported before the clock starts for every row alike (pandas imports it anyway)
    import pyarrow, pyarrow.csv, pyarrow.parquet
except ImportError:
    pass
{imports}
def rss():  # the peak resident memory of this process (VmHWM: reset by exec, unlike ru_maxrss)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
{setup}
base = rss()
t0, c0 = time.perf_counter(), time.process_time()
{op}
sec, cpu = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({{"seconds": sec, "cpu_s": cpu, "peak_mb": rss(), "extra_mb": rss() - base}}))
"""

_COLS = """
n = {rows}
t = np.arange(n) * 1e-4
y = np.sin(2 * np.pi * 5 * t) + 1e-3 * np.random.default_rng(0).standard_normal(n)
est = np.cos(2 * np.pi * 5 * t)
"""

READS = {
    "orthodiff read_table CSV (pyarrow)": (
        "from orthodiff.io import read_table", "", "read_table(CSV, engine='pyarrow')"),
    "orthodiff read_table CSV (numpy)": (
        "from orthodiff.io import read_table", "", "read_table(CSV, engine='numpy')"),
    "pandas.read_csv": ("import pandas as pd", "", "pd.read_csv(CSV)"),
    "pandas.read_csv(engine='pyarrow')": (
        "import pandas as pd", "", "pd.read_csv(CSV, engine='pyarrow')"),
    "numpy.loadtxt": ("", "", "np.loadtxt(CSV, delimiter=',', skiprows=1)"),
    "orthodiff read_table NPY": ("from orthodiff.io import read_table", "", "read_table(NPY)"),
    "numpy.load": ("", "", "np.load(NPY)"),
    "orthodiff read_table Parquet": (
        "from orthodiff.io import read_table", "", "read_table(PQ)"),
    "pandas.read_parquet": ("import pandas as pd", "", "pd.read_parquet(PQ)"),
}

WRITES = {
    "orthodiff write_csv (pyarrow)": (
        "from orthodiff.io import write_csv", _COLS,
        "write_csv(OUT + '.csv', ['time', 'signal', 'estimate'], [t, y, est], "
        "overwrite=True, engine='pyarrow')"),
    "orthodiff write_csv (numpy)": (
        "from orthodiff.io import write_csv", _COLS,
        "write_csv(OUT + '.csv', ['time', 'signal', 'estimate'], [t, y, est], "
        "overwrite=True, engine='numpy')"),
    "pandas.DataFrame.to_csv": (
        "import pandas as pd", _COLS,
        "pd.DataFrame({'time': t, 'signal': y, 'estimate': est}).to_csv(OUT + '.csv', "
        "index=False)"),
    "numpy.savetxt": (
        "", _COLS,
        "np.savetxt(OUT + '.csv', np.column_stack([t, y, est]), delimiter=',', "
        "header='time,signal,estimate', comments='', fmt='%.17g')"),
    "orthodiff write_table NPY": (
        "from orthodiff.io import write_table", _COLS,
        "write_table(OUT + '.npy', ['time', 'signal', 'estimate'], [t, y, est], "
        "overwrite=True)"),
    "numpy.save": ("", _COLS, "np.save(OUT + '.npy', np.column_stack([t, y, est]))"),
    "orthodiff write_table Parquet": (
        "from orthodiff.io import write_table", _COLS,
        "write_table(OUT + '.parquet', ['time', 'signal', 'estimate'], [t, y, est], "
        "overwrite=True)"),
    "pandas.DataFrame.to_parquet": (
        "import pandas as pd", _COLS,
        "pd.DataFrame({'time': t, 'signal': y, 'estimate': est}).to_parquet(OUT + "
        "'.parquet')"),
}


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=str(SRC))


def _measure(imports: str, setup: str, op: str, files: dict) -> dict:
    consts = "".join(f"{k} = {v!r}\n" for k, v in files.items())
    code = _PRELUDE.format(imports=imports + "\n" + consts, setup=setup, op=op)
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True,
                         text=True)
    if out.returncode:
        return {"error": (out.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _cli(csv: str, out: str) -> dict:
    """``orthodiff differentiate CSV -o OUT``: wall and CPU time, the child's peak RSS (this
    process imports nothing heavy, so the RSS it had at the fork does not count)."""
    if os.path.exists(out):
        os.unlink(out)
    cmd = [sys.executable, "-c", "import sys; from orthodiff.cli import main; "
           "sys.exit(main(sys.argv[1:]))", "differentiate", csv, "-o", out, "--cutoff", "300"]
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    sec = time.perf_counter() - t0
    err = p.stderr.read().decode()
    p.stderr.close()
    if status:
        return {"error": err.strip()}
    return {"seconds": sec, "peak_mb": usage.ru_maxrss / 1024,
            "cpu_s": usage.ru_utime + usage.ru_stime}


def _inputs(folder: Path, rows: int) -> dict:
    """The input files, written by a child process (this one stays small)."""
    files = {"CSV": str(folder / "in.csv"), "NPY": str(folder / "in.npy"),
             "PQ": str(folder / "in.parquet"), "OUT": str(folder / "out")}
    code = ("import numpy as np\nfrom orthodiff.io import write_table\n"
            + _COLS.format(rows=rows)
            + "".join(f"write_table({files[k]!r}, ['t', 'y'], [t, y], overwrite=True)\n"
                      for k in ("CSV", "NPY", "PQ")))
    subprocess.run([sys.executable, "-c", code], env=_env(), check=True)
    return files


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rows", type=float, default=1e6, help="rows of the record (default 1e6)")
    p.add_argument("--only", choices=("read", "write", "cli"), action="append",
                   help="run only these groups (repeatable)")
    p.add_argument("--dir", help="folder for the files (default: a temporary one)")
    a = p.parse_args(argv)
    rows = int(a.rows)
    groups = a.only or ["read", "write", "cli"]
    with tempfile.TemporaryDirectory(dir=a.dir) as tmp:
        files = _inputs(Path(tmp), rows)
        size = os.path.getsize(files["CSV"]) / 1e6
        print(f"{rows:.3g} rows (CSV {size:.0f} MB); {os.cpu_count()} CPUs, load "
              f"{os.getloadavg()[0]:.1f}")
        print(f"{'operation':40s} {'seconds':>8s} {'cpu s':>7s} {'peak MB':>8s} "
              f"{'added MB':>9s}")
        table = []
        if "read" in groups:
            table += [(k, *v) for k, v in READS.items()]
        if "write" in groups:
            table += [(k, *v) for k, v in WRITES.items()]
        for name, imports, setup, op in table:
            r = _measure(imports, setup.format(rows=rows), op, files)
            if "error" in r:
                print(f"{name:40s} failed: {r['error']}")
                continue
            print(f"{name:40s} {r['seconds']:8.2f} {r['cpu_s']:7.2f} {r['peak_mb']:8.0f} "
                  f"{r['extra_mb']:9.0f}")
        if "cli" in groups:
            r = _cli(files["CSV"], files["OUT"] + ".csv")
            if "error" in r:
                print(f"{'orthodiff differentiate -o out.csv':40s} failed: {r['error']}")
            else:
                print(f"{'orthodiff differentiate -o out.csv':40s} {r['seconds']:8.2f} "
                      f"{r['cpu_s']:7.2f} {r['peak_mb']:8.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
