"""CTest python_import_without_pythonpath: `import tubecert` in an interpreter started without
PYTHONPATH finds this build's module through the path file tubecert.pth (python/CMakeLists.txt).

    check_import.py BUILD_PYTHON_DIR pth|nopth
Exit 0 when it does, 1 when it does not, 77 (skipped) when this build writes no path file.
"""
import os
import sys

build_python, mode = sys.argv[1], sys.argv[2]
if mode != "pth":
    print("TUBECERT_PYTHON_PTH is off for this build tree: skipped")
    sys.exit(77)
if "PYTHONPATH" in os.environ:
    print("PYTHONPATH is set; this check needs it unset")
    sys.exit(1)
import tubecert  # noqa: E402

where = os.path.realpath(os.path.dirname(tubecert.__file__))
want = os.path.realpath(os.path.join(build_python, "tubecert"))
print(f"tubecert {tubecert.__version__} from {where}")
sys.exit(0 if where == want else 1)
