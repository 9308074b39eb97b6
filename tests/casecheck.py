"""`mpsimplicit check` on a case file, its exit status and standard error captured."""
import io
import sys

from mpsimplicit.cli import main


def check(path, sets=()):
    """``(exit status, stderr text)`` of ``mpsimplicit check PATH --set K=V ...``."""
    argv = ["check", str(path)]
    for k, v in sets:
        argv += ["--set", f"{k}={v}"]
    err = io.StringIO()
    old = sys.stderr
    sys.stderr = err
    try:
        code = main(argv)
    except SystemExit as e:       # argparse-level usage errors
        code = e.code
    finally:
        sys.stderr = old
    return code, err.getvalue()


def assert_one_error_line(err: str):
    """A refused input is one ``mpsimplicit: error:`` line, no traceback."""
    msg = [ln for ln in err.splitlines() if ln.strip()]
    assert len(msg) == 1 and msg[0].startswith("mpsimplicit: error:"), err
    assert "Traceback" not in err
