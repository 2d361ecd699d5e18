"""The shipped stubs (python/rotsync-stubs/) are those of the built module, and mypy accepts
them: regenerated with python/tools/make_stubs.py and compared file by file, then
`mypy --strict` checks the stubs and a user's script (tests/packaging/user_script.py)
against them. Run by ctest as python.stubs.

usage: check_stubs.py SOURCE_DIR WORK_DIR    (PYTHONPATH: the built module)
"""

import filecmp
import os
import shutil
import subprocess
import sys
from pathlib import Path

src, work = Path(sys.argv[1]), Path(sys.argv[2])
shipped = src / "python" / "rotsync-stubs"
shutil.rmtree(work, ignore_errors=True)
made = work / "made"
subprocess.run([sys.executable, str(src / "python" / "tools" / "make_stubs.py"), str(made)],
               check=True)
a = sorted(p.name for p in shipped.glob("*.pyi"))
b = sorted(p.name for p in made.glob("*.pyi"))
stale = [n for n in b if n not in a or not filecmp.cmp(shipped / n, made / n, shallow=False)]
stale += [n for n in a if n not in b]
if stale:
    sys.exit(f"python/rotsync-stubs/ is not the module's: {stale} differ; regenerate with\n"
             f"  PYTHONPATH={os.environ.get('PYTHONPATH', '')} {sys.executable} "
             "python/tools/make_stubs.py python/rotsync-stubs")

# mypy reads stubs from MYPYPATH as a package named like the module.
pkg = work / "mypypath" / "rotsync"
shutil.copytree(shipped, pkg)
env = dict(os.environ, MYPYPATH=str(work / "mypypath"), MYPY_CACHE_DIR=str(work / "cache"))
env.pop("PYTHONPATH", None)  # the stubs, not the module, give the types
files = [str(p) for p in sorted(pkg.glob("*.pyi"))]
subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-error-summary",
                str(src / "tests" / "packaging" / "user_script.py"), *files],
               cwd=work, env=env, check=True)
print(f"stubs: {len(a)} files current, mypy --strict clean")
