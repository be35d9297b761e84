"""Rewrites the include paths of the machine the ROS 2 wheels were built on
(/opt/python/cp311-cp311/...) in the venv's exported CMake files to this
venv's own Python and numpy include directories (shared/ROS_ENV.md, item 4).
Idempotent. Usage: python fix_wheel_cmake.py VENV"""

import pathlib
import sys
import sysconfig

import numpy

venv = pathlib.Path(sys.argv[1])
py_include = sysconfig.get_paths()["include"]
np_include = numpy.get_include()
old = {
    "/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include": np_include,
    "/opt/python/cp311-cp311/include/python3.11": py_include,
}
changed = 0
for path in (venv / "share").rglob("*.cmake"):
    text = path.read_text(errors="surrogateescape")
    new = text
    for a, b in old.items():
        new = new.replace(a, b)
    if new != text:
        path.write_text(new, errors="surrogateescape")
        changed += 1
print(f"fixed {changed} CMake files", file=sys.stderr)
