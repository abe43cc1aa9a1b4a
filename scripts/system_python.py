"""Re-runs a script under Debian's /usr/bin/python3 when another python3 (pyenv, venv) came first
on PATH and lacks Debian's packages (python3-numpy, python3-h5py, python3-matplotlib,
python3-yaml). Standard library only, so it imports under any interpreter."""
import os
import sys

SYSTEM_PYTHON = "/usr/bin/python3"


def reexec_if_not_system():
    """Replaces this process with the same script under /usr/bin/python3, unless it already runs
    there or there is none; then it returns and the caller re-raises its ImportError."""
    if os.path.exists(SYSTEM_PYTHON) and os.path.realpath(sys.executable) != os.path.realpath(
            SYSTEM_PYTHON):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON] + sys.argv)
