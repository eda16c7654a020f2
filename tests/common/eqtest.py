"""What every Python driver of the command shares (docs/testing.md, "A Python CLI test"):

    import os, sys
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
    from eqtest import check, skip, run, tempdir, finish

    check(cond, what)          one named check; prints "FAIL what" when cond is false; returns cond
    skip(what)                 a check that could not run here; prints "SKIP what"
    require(tool, package)     exit 77 (ctest: Skipped) when the program `tool` is not installed
    run(exe, *args, ...)       the command's (exit status, stdout, stderr), text, with a timeout
    tempdir(name)              a private temporary directory, removed at exit unless a check failed
    finish()                   prints "N passed, N failed" (and ", N skipped"); the exit status:
                               1 on any failure or when no check ran, 77 when a check was
                               skipped, else 0:  sys.exit(finish())

A driver whose checks passed but some of which could not run exits 77, which ctest reports as
"Skipped" (SKIP_RETURN_CODE, tests/CMakeLists.txt): a check that did not run never passes.
"""
import atexit
import shutil
import subprocess
import sys
import tempfile

SKIPPED = 77  # ctest's SKIP_RETURN_CODE for every test (tests/CMakeLists.txt)

_count = {"passed": 0, "failed": 0, "skipped": 0}
_dirs = []


def check(cond, what, verbose=False):
    """One named check. verbose also prints "ok what" when it holds."""
    if cond:
        _count["passed"] += 1
        if verbose:
            print("ok", what)
    else:
        _count["failed"] += 1
        print("FAIL", what)
    return cond


def skip(what):
    """A check that cannot run on this machine: counted, printed, and the test reports Skipped."""
    _count["skipped"] += 1
    print("SKIP", what)


def failures():
    return _count["failed"]


def require(tool, package):
    """Stop with exit 77 (Skipped) when the program tool is not on PATH; returns its path."""
    path = shutil.which(tool)
    if path is None:
        print("SKIP: %s is not installed (apt-get install %s; scripts/setup installs it)"
              % (tool, package))
        sys.exit(SKIPPED)
    return path


def run(exe, *args, stdin=None, timeout=60, **kw):
    """Runs exe with args; returns (exit status, stdout, stderr) as text."""
    p = subprocess.run([exe, *args], capture_output=True, text=True, timeout=timeout, input=stdin,
                       **kw)
    return p.returncode, p.stdout, p.stderr


def _remove_dirs():
    if _count["failed"]:
        for d in _dirs:
            print("kept for inspection:", d)
        return
    for d in _dirs:
        shutil.rmtree(d, ignore_errors=True)


def tempdir(name):
    """A new private directory eqtune-NAME-XXXX in $TMPDIR, removed at exit unless a check
    failed (then it is kept, and named, for inspection)."""
    d = tempfile.mkdtemp(prefix="eqtune-%s-" % name)
    if not _dirs:
        atexit.register(_remove_dirs)
    _dirs.append(d)
    return d


def finish():
    """Prints the tally; returns the exit status (1: a failure or no check at all, 77: a check
    skipped, 0: every check ran and passed)."""
    passed, failed, skipped = _count["passed"], _count["failed"], _count["skipped"]
    line = "%d passed, %d failed" % (passed, failed)
    if skipped:
        line += ", %d skipped" % skipped
    print(line)
    if failed:
        return 1
    if passed == 0:
        print("FAIL no check ran")
        return 1
    return SKIPPED if skipped else 0
