"""pip's build of the Python module: runs the project's CMake build of target rotsync_python.

The version is CMakeLists.txt's project(VERSION). The extension is built in a CMake build
directory of its own under setuptools' build_temp, configured with the module only (no CLI,
tests or examples). ROTSYNC_CMAKE_BUILD_DIR=<dir> builds it in an existing build directory
instead (one configured with -DROTSYNC_BUILD_PYTHON=ON, e.g. build/release), so that
`pip install .` reuses a developer's build. CMAKE_BUILD_PARALLEL_LEVEL sets the jobs, and the
CMAKE_CXX_COMPILER_LAUNCHER environment variable (e.g. ccache) is honoured by CMake itself.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version() -> str:
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    m = re.search(r"project\(\s*rotsync\s+VERSION\s+([0-9][0-9.]*)", text)
    if not m:
        raise RuntimeError("CMakeLists.txt: project(rotsync VERSION x.y.z) not found")
    return m.group(1)


class CMakeExtension(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        target = Path(self.get_ext_fullpath(ext.name)).resolve()
        given = os.environ.get("ROTSYNC_CMAKE_BUILD_DIR")
        if given:
            build_dir = Path(given).resolve()
            if not (build_dir / "CMakeCache.txt").is_file():
                raise RuntimeError(f"ROTSYNC_CMAKE_BUILD_DIR={given}: not a CMake build directory")
        else:
            build_dir = Path(self.build_temp).resolve() / "cmake"
            build_dir.mkdir(parents=True, exist_ok=True)
            configure = [
                "cmake", "-S", str(ROOT), "-B", str(build_dir),
                "-DCMAKE_BUILD_TYPE=Release",
                "-DROTSYNC_BUILD_PYTHON=ON",
                "-DROTSYNC_BUILD_TESTS=OFF",
                "-DROTSYNC_BUILD_CLI=OFF",
                "-DROTSYNC_BUILD_EXAMPLES=OFF",
                f"-DPython3_EXECUTABLE={sys.executable}",
            ]
            if shutil.which("ninja"):
                configure += ["-G", "Ninja"]
            subprocess.run(configure, check=True)
        build = ["cmake", "--build", str(build_dir), "--target", "rotsync_python"]
        if "CMAKE_BUILD_PARALLEL_LEVEL" not in os.environ:
            build += ["--parallel", str(os.cpu_count() or 1)]
        subprocess.run(build, check=True)
        built = sorted((build_dir / "python").glob("rotsync*.so"))
        if len(built) != 1:
            raise RuntimeError(f"{build_dir / 'python'}: expected one rotsync*.so, found {built}")
        if not target.name.endswith(built[0].name[len("rotsync"):]):
            raise RuntimeError(f"{built[0]} was built for another Python than {sys.executable} "
                               f"(expected {target.name}); configure with -DPython3_EXECUTABLE")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    version=project_version(),
    packages=["rotsync-stubs"],
    package_dir={"rotsync-stubs": "python/rotsync-stubs"},
    package_data={"rotsync-stubs": ["*.pyi"]},
    ext_modules=[CMakeExtension("rotsync")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
