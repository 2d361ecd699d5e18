"""The Python module as `cmake --install` put it: imports from the prefix's site directory,
reports the project's version, and mypy checks a user's script against the installed stubs.

usage: check_installed.py SITE_DIR WORK_DIR   (ROTSYNC_VERSION: CMakeLists.txt's version)
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

site, work = Path(sys.argv[1]), Path(sys.argv[2])
here = Path(__file__).resolve().parent
if not any(site.glob("rotsync*.so")):
    sys.exit(f"{site}: no rotsync*.so installed")
if not (site / "rotsync-stubs" / "__init__.pyi").is_file():
    sys.exit(f"{site}: no rotsync-stubs/__init__.pyi installed")

shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
env = dict(os.environ, PYTHONPATH=str(site), MYPY_CACHE_DIR=str(work / "mypy-cache"))
# Run from an empty directory, so that nothing but the site directory can provide `rotsync`.
probe = "import rotsync; print(rotsync.__file__); print(rotsync.__version__)"
out = subprocess.run([sys.executable, "-c", probe], cwd=work, env=env, check=True,
                     capture_output=True, text=True).stdout.split()
if not out[0].startswith(str(site)):
    sys.exit(f"rotsync imported from {out[0]}, not from {site}")
if out[1] != os.environ["ROTSYNC_VERSION"]:
    sys.exit(f"rotsync.__version__ {out[1]} != project version {os.environ['ROTSYNC_VERSION']}")
subprocess.run([sys.executable, str(here / "user_script.py")], cwd=work, env=env, check=True)
subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-error-summary",
                str(here / "user_script.py")], cwd=work, env=env, check=True)
print("installed module and stubs: ok")
