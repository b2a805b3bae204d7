"""Mutation testing of the core modules with mutmut (by hand, not in CI: it is slow).

Each module is mutated on its own, against the test files that cover it (``COVERAGE``
below), so a mutant counts as killed only by the tests meant to check that module, and a
run of one module does not pay for the whole suite. For every module the script

1. copies ``src/``, ``tests/`` and ``pyproject.toml`` into a scratch project
   (``build/mutation/<module>/``, git-ignored), whose ``[tool.mutmut]`` section names
   that module and its tests;
2. runs ``mutmut run`` there (mutmut copies the tree into ``mutants/`` and imports the
   package from ``mutants/src``; it runs, for each mutant, only the selected tests that
   reach the mutated function, and stops a mutant after
   ``timeout_multiplier * (its tests' clean time) + timeout_constant`` seconds);
3. reads the verdicts back (``mutmut results --all true``, ``mutmut show``) and writes a
   markdown summary: per module the mutants, killed, survived, timeout, no-tests and
   not-checked counts and the kill rate, then every survivor as ``file:line`` and its diff.

Requirements: ``pip install -e ".[test,mutation]"`` in a virtual environment of its own
(mutmut pins its own dependencies), then run this script with that environment's python::

    python3 -m venv /tmp/mutvenv
    /tmp/mutvenv/bin/pip install -e ".[test,mutation]"
    /tmp/mutvenv/bin/python tools/mutation.py src/orthodiff/discrete/analysis.py \\
        --budget 900 --output build/mutation/analysis.md
    /tmp/mutvenv/bin/python tools/mutation.py --list      # the module -> tests mapping
    /tmp/mutvenv/bin/python tools/mutation.py             # every module in the mapping

A module's test subset can be overridden on the command line:
``src/orthodiff/families/laguerre.py=tests/test_families.py,tests/test_iir.py``.

Kill rate = killed / mutants. Timeouts, "no tests" (no selected test reaches the function)
and mutants left unchecked when ``--budget`` ran out are *not* counted as killed; they have
columns of their own. mutmut mutates code inside functions and methods only (module-level
constants and class bodies are not mutated).
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Module -> the test files that check it. Source-reading tests (test_layering, test_docstrings,
# test_doctests, test_readme) are left out: mutmut rewrites every function into a trampoline,
# which they would flag for reasons unrelated to the mutant. CLI tests that start a subprocess
# would import the unmutated package, so they are left out as well.
_DISCRETE_TESTS = ["tests/test_contract.py", "tests/test_golden.py", "tests/test_guards.py"]
COVERAGE: dict[str, list[str]] = {
    # leaf helpers
    "src/orthodiff/_validation.py": [
        "tests/test_inputs.py", "tests/test_guards.py", "tests/test_contract.py",
        "tests/test_dtype_hints.py",
    ],
    # families
    "src/orthodiff/families/base.py": [
        "tests/test_families.py", "tests/test_spectra.py", "tests/test_contract.py",
        "tests/test_tables.py", "tests/test_audit.py", "tests/test_irregular.py",
        "tests/test_mutation_families_base.py",
    ],
    "src/orthodiff/families/jacobi.py": [
        "tests/test_families.py", "tests/test_spectra.py", "tests/test_tables.py",
        "tests/test_contract.py", "tests/test_golden.py", "tests/test_audit.py",
        "tests/test_irregular.py", "tests/test_mutation_jacobi.py", "tests/test_jacobi_bounds.py",
        "tests/test_mutation_families_base.py", "tests/test_mutation_jacobi_rerun.py",
    ],
    "src/orthodiff/families/jacobi_fourier.py": [
        "tests/test_families.py", "tests/test_spectra.py", "tests/test_tables.py",
        "tests/test_audit.py", "tests/test_mutation_jacobi_fourier.py",
    ],
    "src/orthodiff/families/laguerre.py": [
        "tests/test_families.py", "tests/test_spectra.py", "tests/test_laguerre.py",
        "tests/test_guards.py", "tests/test_iir.py", "tests/test_svf.py",
    ],
    "src/orthodiff/families/hermite.py": [
        "tests/test_families.py", "tests/test_spectra.py", "tests/test_hermite.py",
        "tests/test_tables.py", "tests/test_guards.py", "tests/test_mutation_hermite.py",
    ],
    # discrete realisations
    "src/orthodiff/discrete/analysis.py": ["tests/test_analysis.py"],
    # base.py's helpers (chunks, float32, overflow messages) are reached from these
    "src/orthodiff/discrete/base.py": [
        "tests/test_fir.py", "tests/test_iir.py", *_DISCRETE_TESTS, "tests/test_chunks.py",
        "tests/test_containers.py", "tests/test_inputs.py", "tests/test_fast_paths.py",
        "tests/test_fir_stream.py", "tests/test_svf.py", "tests/test_recursive.py",
        "tests/test_mutation_iir_docs.py", "tests/test_mutation_discrete_base.py",
    ],
    "src/orthodiff/discrete/fir.py": [
        "tests/test_fir.py", "tests/test_fir_stream.py", "tests/test_audit.py",
        "tests/test_irregular.py", "tests/test_mutation_fir.py", *_DISCRETE_TESTS,
    ],
    "src/orthodiff/discrete/iir.py": [
        "tests/test_iir.py", "tests/test_audit.py", *_DISCRETE_TESTS, "tests/test_export.py",
        "tests/test_export_hostile.py", "tests/test_inputs.py", "tests/test_api.py",
        "tests/test_chunks.py", "tests/test_containers.py", "tests/test_mutation_iir_docs.py",
        "tests/test_mutation_iir_design.py", "tests/test_mutation_iir_rerun.py",
    ],
    "src/orthodiff/discrete/recursive.py": [
        "tests/test_recursive.py", "tests/test_audit.py", "tests/test_fast_paths.py",
        *_DISCRETE_TESTS,
    ],
    "src/orthodiff/discrete/svf.py": [
        "tests/test_svf.py", "tests/test_audit.py", "tests/test_fast_paths.py", *_DISCRETE_TESTS,
        "tests/test_mutation_svf_filter.py", "tests/test_mutation_svf_design.py",
        "tests/test_svf_continuous.py",
    ],
    "src/orthodiff/discrete/irregular.py": ["tests/test_irregular.py"],
    "src/orthodiff/discrete/containers.py": [
        "tests/test_containers.py", "tests/test_chunks.py", "tests/test_mutation_containers.py",
    ],
    # spectra and tuning
    "src/orthodiff/spectra.py": [
        "tests/test_spectra.py", "tests/test_tables.py", "tests/test_mutation_spectra.py",
    ],
    "src/orthodiff/tuning/measures.py": ["tests/test_tuning.py", "tests/test_tuning_messages.py"],
    "src/orthodiff/tuning/problem.py": ["tests/test_tuning.py", "tests/test_tuning_messages.py"],
    "src/orthodiff/tuning/search.py": ["tests/test_tuning.py", "tests/test_tuning_messages.py"],
    "src/orthodiff/tuning/results.py": ["tests/test_tuning.py", "tests/test_tuning_messages.py"],
    # estimation and detection
    "src/orthodiff/estimation/estimators.py": [
        "tests/test_estimation.py", "tests/test_estimation_cases.py", "tests/test_fast_paths.py",
        "tests/test_robust_apps.py", "tests/test_mutation_estimators_online.py",
        "tests/test_mutation_estimators_checks.py", "tests/test_estimation_scale.py",
        "tests/test_mutation_estimators_rerun.py",
    ],
    "src/orthodiff/detection/residual.py": [
        "tests/test_detection_residual.py", "tests/test_audit.py",
        "tests/test_mutation_residual.py",
    ],
}

# Tests that assert a warning is attributed to the caller's file: mutmut's trampoline adds a
# frame (mutmut/mutation/trampoline.py), so they fail in the clean run under mutmut whatever
# the mutant. Always deselected; their mutants must be checked by hand (docs/mutation.md).
CALLER_ATTRIBUTION_TESTS = [
    "tests/test_families.py::test_warnings_point_at_the_callers_line",
    "tests/test_guards.py::test_omitting_order_is_deprecated_and_keeps_the_smoother",
    "tests/test_guards.py::test_under_sampled_kernel_warns_with_the_measured_error",
    "tests/test_tuning.py::test_deprecated_flat_keywords_give_the_same_result",
    "tests/test_mutation_iir_docs.py::test_the_hold_warning_points_at_the_callers_line",
    "tests/test_mutation_iir_design.py::test_design_warnings_point_at_the_callers_line",
    "tests/test_mutation_svf_design.py::test_svf_warnings_point_at_the_callers_line",
    # not caller attribution, but also failing under mutmut whatever the mutant: mutmut forks
    # each mutant's worker from a process whose clean run started Dask's thread pool, and a
    # forked pool has no threads, so an explicit scheduler="threads" compute() hangs (the
    # runs use DASK_SCHEDULER=synchronous, see _mutmut_env)
    "tests/test_containers.py::test_dask_chunks_shorter_than_the_window_and_a_threaded_run",
]

# mutmut's verdicts, as `mutmut results` prints them, grouped into the summary's columns
_COLUMN_OF_STATUS = {
    "killed": "killed",
    "caught by type check": "killed",
    "survived": "survived",
    "timeout": "timeout",
    "no tests": "no tests",
    "not checked": "not checked",
    "check was interrupted by user": "not checked",
    "skipped": "not checked",
}
_COLUMNS = ["killed", "survived", "timeout", "no tests", "not checked", "other"]


@dataclass
class ModuleResult:
    module: str
    tests: list[str]
    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(_COLUMNS, 0))
    survivors: list[tuple[str, str, str]] = field(default_factory=list)  # (name, file:line, diff)
    unsure: list[tuple[str, str, str, str]] = field(default_factory=list)  # + status
    seconds: float = 0.0
    budget_hit: bool = False
    error: str = ""

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    @property
    def kill_rate(self) -> str:
        return f"{100.0 * self.counts['killed'] / self.total:.1f} %" if self.total else "-"


def _toml_list(items: list[str]) -> str:
    quoted = ('"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"' for s in items)
    return "[" + ", ".join(quoted) + "]"


def _scratch_pyproject(text: str, module: str, tests: list[str], args) -> str:
    """The project's pyproject.toml with its [tool.mutmut] section replaced by this run's."""
    text = re.sub(r"(?ms)^\[tool\.mutmut\]\n.*?(?=^\[|\Z)", "", text)
    section = "\n".join([
        "[tool.mutmut]",
        'source_paths = ["src"]',
        f"only_mutate = {_toml_list([module])}",
        f"pytest_add_cli_args_test_selection = {_toml_list(tests)}",
        "pytest_add_cli_args = "
        + _toml_list(["-p", "no:cacheprovider",
                      *(f"--deselect={t}" for t in
                        [*CALLER_ATTRIBUTION_TESTS, *(getattr(args, "deselect", None) or [])])]),
        f"timeout_multiplier = {float(args.timeout_multiplier)}",
        f"timeout_constant = {float(args.timeout_constant)}",
        "use_git_change_detection = false",
        "",
    ])
    return text.rstrip() + "\n\n" + section


def scratch_name(module: str) -> str:
    """The scratch folder's name: the module's stem, with its package for ``base.py``."""
    path = Path(module)
    if path.stem in ("base", "__init__"):
        return f"{path.parent.name}_{path.stem}"
    return path.stem


def _prepare(module: str, tests: list[str], args) -> Path:
    work = Path(args.workdir).resolve() / scratch_name(module)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", ".pytest_cache")
    if getattr(args, "resume", False) and (work / "mutants").is_dir():
        # Keep the mutants and their verdicts; bring in this tree's tests. mutmut then
        # collects coverage for the new or changed tests and re-tests the survivors and
        # "no tests" mutants of the functions they reach. The source must be unchanged.
        for mutated in (work / "mutants" / "src").rglob("*.py"):
            original = ROOT / mutated.relative_to(work / "mutants")
            copied = work / mutated.relative_to(work / "mutants")
            if original.exists() and copied.exists() and \
                    original.read_bytes() != copied.read_bytes():
                raise SystemExit(f"--resume: {original} differs from the source the mutants "
                                 f"were made from; run without --resume")
        shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore, dirs_exist_ok=True)
    else:
        if work.exists():
            shutil.rmtree(work)
        work.mkdir(parents=True)
        shutil.copytree(ROOT / "src", work / "src", ignore=ignore)
        shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore)
    for extra in ("README.md", "docs"):  # some tests read them
        source = ROOT / extra
        if source.is_dir():
            shutil.copytree(source, work / extra, ignore=ignore, dirs_exist_ok=True)
        elif source.exists():
            shutil.copy2(source, work / extra)
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    (work / "pyproject.toml").write_text(
        _scratch_pyproject(pyproject, module, tests, args), encoding="utf-8")
    return work


def _mutmut_env() -> dict:
    """The environment of mutmut's runs: the CI hypothesis profile, no PYTHONPATH (mutmut puts
    mutants/src first; nothing may shadow it), and Dask's synchronous scheduler (a thread pool
    inherited through mutmut's fork has no threads: every threaded compute() would hang until
    the mutant's timeout, 42 false timeouts in the first containers.py run)."""
    env = dict(os.environ, HYPOTHESIS_PROFILE=os.environ.get("HYPOTHESIS_PROFILE", "ci"))
    env.setdefault("DASK_SCHEDULER", "synchronous")
    env.pop("PYTHONPATH", None)
    return env


def _mutmut(work: Path, *argv: str, timeout: float | None = None,
            log=None) -> subprocess.CompletedProcess:
    env = _mutmut_env()
    return subprocess.run([sys.executable, "-m", "mutmut", *argv], cwd=work, env=env, text=True,
                          stdout=log or subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)


def _run_with_budget(work: Path, args, log_path: Path) -> tuple[int, bool]:
    """`mutmut run`, interrupted (SIGINT to its process group, as Ctrl-C) after --budget s."""
    env = _mutmut_env()
    cmd = [sys.executable, "-m", "mutmut", "run", "--max-children", str(args.max_children),
           *(getattr(args, "only", None) or [])]
    with open(log_path, "w", encoding="utf-8") as log:
        proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            return proc.wait(timeout=args.budget), False
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            return proc.returncode, True


def _function_spans(source: str) -> dict[str, tuple[int, int]]:
    """mutmut's mangled name (x_f, xǁClassǁmethod) -> (first line incl. decorators, last line)."""
    spans: dict[str, tuple[int, int]] = {}

    def visit(node, cls):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                start = min([d.lineno for d in child.decorator_list] + [child.lineno])
                key = f"x\u01c1{cls}\u01c1{child.name}" if cls else f"x_{child.name}"
                spans[key] = (start, child.end_lineno)
            elif isinstance(child, ast.ClassDef) and cls is None:
                visit(child, child.name)

    visit(ast.parse(source), None)
    return spans


def _locate(name: str, diff: str, module: str, lines: list[str], spans) -> str:
    """file:line of the first line a mutant changes (found in the original function's span)."""
    key = name.rsplit(".", 1)[-1].split("__mutmut_")[0]
    start, end = spans.get(key, (1, len(lines)))
    removed = [ln[1:] for ln in diff.splitlines()
               if ln.startswith("-") and not ln.startswith("---")]
    offset = None
    m = re.search(r"^@@ -(\d+)", diff, re.M)
    if m:
        hunk, k = int(m.group(1)), 0
        for ln in diff.split("@@", 2)[-1].splitlines()[1:]:
            if ln.startswith("-"):
                break
            if not ln.startswith("+"):
                k += 1
        offset = hunk + k - 1
    if removed:
        target = removed[0].strip()
        hits = [i for i in range(start - 1, end) if lines[i].strip() == target]
        if hits:
            guess = start - 1 + (offset or 0)
            best = min(hits, key=lambda i: abs(i - guess))
            return f"{module}:{best + 1}"
    return f"{module}:{start}"


# One interpreter prints the diffs of many mutants (a `mutmut show` per mutant re-reads every
# verdict file and takes about a second each under load).
_SHOW_MANY = """
import json, sys
from mutmut.mutation.diff_apply import get_diff_for_mutant
out = {}
for name in json.load(sys.stdin):
    try:
        out[name] = get_diff_for_mutant(name)
    except Exception as exc:  # a mutant mutmut cannot show: say so in the report
        out[name] = f"(no diff: {exc!r})"
json.dump(out, sys.stdout)
"""


def _diffs(work: Path, names: list[str]) -> dict[str, str]:
    if not names:
        return {}
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    proc = subprocess.run([sys.executable, "-c", _SHOW_MANY], cwd=work, env=env, text=True,
                          input=json.dumps(names), capture_output=True, timeout=1800)
    if proc.returncode != 0:
        raise SystemExit(f"showing the mutants failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout)


def _collect(work: Path, module: str, tests: list[str], res: ModuleResult) -> None:
    out = _mutmut(work, "results", "--all", "true", timeout=600).stdout
    source = (ROOT / module).read_text(encoding="utf-8")
    lines = source.splitlines()
    spans = _function_spans(source)
    shown: list[tuple[str, str, str]] = []
    for line in out.splitlines():
        m = re.match(r"^\s+(\S+__mutmut_\d+): (.+)$", line)
        if not m:
            continue
        name, status = m.group(1), m.group(2).strip()
        column = _COLUMN_OF_STATUS.get(status, "other")
        res.counts[column] += 1
        if column in ("survived", "timeout", "other"):
            shown.append((name, status, column))
    diffs = _diffs(work, [name for name, _, _ in shown])
    for name, status, column in shown:
        diff = diffs.get(name, "")
        where = _locate(name, diff, module, lines, spans)
        if column == "survived":
            res.survivors.append((name, where, diff.strip()))
        else:
            res.unsure.append((name, where, diff.strip(), status))


def run_module(module: str, tests: list[str], args) -> ModuleResult:
    res = ModuleResult(module, tests)
    t0 = time.monotonic()
    work = _prepare(module, tests, args)
    log_path = work / "mutmut-run.log"
    print(f"[mutation] {module}: mutmut run with {' '.join(tests)} (log: {log_path})", flush=True)
    code, res.budget_hit = _run_with_budget(work, args, log_path)
    if code not in (0, None) and not res.budget_hit:
        tail = log_path.read_text(encoding="utf-8", errors="replace").splitlines()[-15:]
        res.error = f"mutmut run exited with {code}:\n" + "\n".join(tail)
    _collect(work, module, tests, res)
    res.seconds = time.monotonic() - t0
    print(f"[mutation] {module}: {res.total} mutants, {res.counts['killed']} killed, "
          f"{res.counts['survived']} survived ({res.seconds:.0f} s)", flush=True)
    return res


def write_report(results: list[ModuleResult], path: Path, args) -> None:
    out = ["# Mutation run", "",
           f"mutmut, per-mutant timeout {args.timeout_multiplier} x clean time + "
           f"{args.timeout_constant} s, {args.max_children} workers"
           + (f", budget {args.budget:.0f} s per module" if args.budget else "") + ".", "",
           "Kill rate = killed / mutants (timeouts, no-tests and not-checked are not kills).", "",
           "| module | tests | mutants | " + " | ".join(_COLUMNS) + " | kill rate | time |",
           "|---|---|---:|" + "---:|" * len(_COLUMNS) + "---:|---:|"]
    for r in results:
        tests = ", ".join(Path(t).name for t in r.tests)
        note = " (budget ran out)" if r.budget_hit else ""
        out.append(f"| `{r.module}` | {tests} | {r.total} | "
                   + " | ".join(str(r.counts[c]) for c in _COLUMNS)
                   + f" | {r.kill_rate} | {r.seconds:.0f} s{note} |")
    for r in results:
        if r.error:
            out += ["", f"## {r.module}: error", "", "```", r.error, "```"]
        if r.survivors:
            out += ["", f"## Survivors in `{r.module}`", ""]
            for name, where, diff in r.survivors:
                out += [f"### {where} (`{name}`)", "", "```diff", diff, "```", ""]
        if r.unsure:
            out += ["", f"## Timeouts and other verdicts in `{r.module}`", ""]
            for name, where, diff, status in r.unsure:
                out += [f"### {where} (`{name}`): {status}", "", "```diff", diff, "```", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out).rstrip() + "\n", encoding="utf-8")


def _parse_modules(items: list[str]) -> list[tuple[str, list[str]]]:
    chosen = []
    for item in items or list(COVERAGE):
        module, _, tests = item.partition("=")
        module = Path(module).as_posix()
        if tests:
            chosen.append((module, [t for t in tests.split(",") if t]))
        elif module in COVERAGE:
            chosen.append((module, COVERAGE[module]))
        else:
            raise SystemExit(f"tools/mutation.py: no tests are mapped to {module!r}; add it to "
                             f"COVERAGE or give them as {module}=tests/test_a.py,tests/test_b.py")
        if not (ROOT / module).is_file():
            raise SystemExit(f"tools/mutation.py: {module!r} is not a file under {ROOT}")
        missing = [t for t in chosen[-1][1] if not (ROOT / t).is_file()]
        if missing:
            raise SystemExit(f"tools/mutation.py: test files {missing} of {module!r} do not "
                             f"exist under {ROOT}")
    return chosen


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("modules", nargs="*",
                   help="source files (default: every module in COVERAGE), optionally "
                        "module=tests/a.py,tests/b.py to choose the tests")
    p.add_argument("--list", action="store_true", help="print the module -> tests mapping and exit")
    p.add_argument("--output", default="build/mutation/report.md", help="markdown summary to write")
    p.add_argument("--workdir", default="build/mutation", help="scratch projects (git-ignored)")
    p.add_argument("--only", action="append", default=[], metavar="PATTERN",
                   help="run only the mutants whose names match (fnmatch, repeatable), e.g. "
                        "'orthodiff.estimation.estimators.x_least_squares__mutmut_*'; the "
                        "summary still counts every mutant of the module")
    p.add_argument("--resume", action="store_true",
                   help="keep an earlier run's mutants and verdicts (same source) and re-test "
                        "its survivors with this tree's tests (new test files must be in the "
                        "module's test list or given as MODULE=TESTS)")
    p.add_argument("--max-children", type=int, default=2, help="parallel mutant workers")
    p.add_argument("--timeout-multiplier", type=float, default=5.0,
                   help="per-mutant timeout = this x the clean time of its tests + constant")
    p.add_argument("--timeout-constant", type=float, default=5.0, help="seconds, see above")
    p.add_argument("--deselect", action="append", default=[], metavar="NODEID",
                   help="a test to leave out of every pytest run (repeatable), e.g. one that "
                        "checks a warning's stack frame, which mutmut's trampoline adds to")
    p.add_argument("--budget", type=float, default=None,
                   help="wall-clock seconds per module; unchecked mutants are reported as such")
    args = p.parse_args(argv)
    if args.list:
        for module, tests in COVERAGE.items():
            print(f"{module}: {' '.join(tests)}")
        return 0
    try:
        import mutmut  # noqa: F401
    except ImportError:
        raise SystemExit(
            "tools/mutation.py needs mutmut in the running python: "
            'pip install -e ".[test,mutation]" (in a virtual environment of its own)') from None
    chosen = _parse_modules(args.modules)
    results = []
    output = Path(args.output)
    for module, tests in chosen:
        results.append(run_module(module, tests, args))
        write_report(results, output, args)  # after every module: a partial run is not lost
    print(f"[mutation] summary written to {output}")
    return 1 if any(r.error for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
