"""The command line run in this process (lpv.cli.main), reported as subprocess.run reports
`python -m lpv`: exit status, stdout and stderr. A fresh Python that imports lpv costs
about 0.4 s of CPU per call, so tests of what a command does run it here; the tests of the
entry point itself (test_cli.py: a render, a bad file's exit status 2, no GL context) keep
a subprocess."""

import contextlib
import io
import os
import subprocess

from lpv import cli


def run(*args, cwd=None) -> subprocess.CompletedProcess:
    argv = [str(a) for a in args]
    out, err = io.StringIO(), io.StringIO()
    with (
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        contextlib.chdir(cwd or os.getcwd()),
    ):
        try:
            status = cli.main(argv)
        except SystemExit as exc:  # argparse's --help and the like
            status = exc.code if isinstance(exc.code, int) else 1
    return subprocess.CompletedProcess(["lpv", *argv], status, out.getvalue(), err.getvalue())
