"""`pip install --no-build-isolation --no-index .` into a venv made with
--system-site-packages (numpy, setuptools and mypy from Debian), from a copy of the source
tree, so that the tree is not written to. Then the venv's python imports the module from the
venv's site-packages and mypy finds the stubs there (PEP 561).

usage: pip_install.py SOURCE_DIR WORK_DIR
ROTSYNC_CMAKE_BUILD_DIR, when set, makes setup.py build in that CMake build directory.
"""

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

src, work = Path(sys.argv[1]), Path(sys.argv[2])
here = Path(__file__).resolve().parent
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)

# What the package build reads: the CMake project, the library and the bindings.
copy = work / "src"
keep = ["CMakeLists.txt", "pyproject.toml", "setup.py", "cmake", "include", "src", "python",
        "docs/python.md"]
for name in keep:
    s, d = src / name, copy / name
    d.parent.mkdir(parents=True, exist_ok=True)
    if s.is_dir():
        shutil.copytree(s, d, ignore=shutil.ignore_patterns("__pycache__"))
    else:
        shutil.copy2(s, d)

venv.EnvBuilder(system_site_packages=True, with_pip=False).create(work / "venv")
py = str(work / "venv" / "bin" / "python")
env = dict(os.environ, PIP_NO_INPUT="1", PIP_DISABLE_PIP_VERSION_CHECK="1",
           MYPY_CACHE_DIR=str(work / "mypy-cache"))
env.pop("PYTHONPATH", None)
subprocess.run([py, "-m", "pip", "install", "--no-build-isolation", "--no-index", "-q",
                str(copy)], cwd=work, env=env, check=True)

out = subprocess.run([py, "-c", "import rotsync; print(rotsync.__file__)"], cwd=work, env=env,
                     check=True, capture_output=True, text=True).stdout.strip()
site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_path('platlib'))"],
                      env=env, check=True, capture_output=True, text=True).stdout.strip()
if not out.startswith(site):
    sys.exit(f"rotsync imported from {out}, not from the venv's {site}")
if not (Path(site) / "rotsync-stubs" / "__init__.pyi").is_file():
    sys.exit(f"{site}: pip installed no rotsync-stubs/__init__.pyi")
version = subprocess.run([py, "-m", "pip", "show", "rotsync"], env=env, check=True,
                         capture_output=True, text=True).stdout
if f"Version: {os.environ['ROTSYNC_VERSION']}" not in version:
    sys.exit(f"pip show rotsync:\n{version}\nexpected version {os.environ['ROTSYNC_VERSION']}")
subprocess.run([py, str(here / "user_script.py")], cwd=work, env=env, check=True)
subprocess.run([py, "-m", "mypy", "--strict", "--no-error-summary", str(here / "user_script.py")],
               cwd=work, env=env, check=True)
print(f"pip install: ok ({out})")
