# The Python module `fitbench` (pybind11, Debian's pybind11-dev): fit, refine, predict and models from
# Python, returning the JSON documents the command line writes, as Python objects. Installed into
# <prefix>/lib/python3.X/dist-packages (on Debian's sys.path for the prefix /usr/local); set
# FITBENCH_PYTHON_INSTALL_DIR to put it elsewhere. Tests: python/tests (pytest).
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 REQUIRED)

# NO_EXTRAS: no link-time optimisation of one small binding file (it only lengthened the link).
pybind11_add_module(fitbench_python NO_EXTRAS fitbench_module.cc)
set_target_properties(fitbench_python PROPERTIES OUTPUT_NAME fitbench)
target_link_libraries(fitbench_python PRIVATE fitbench::fitbench)
target_compile_options(fitbench_python PRIVATE -Wall -Wextra)

set(FITBENCH_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS fitbench_python LIBRARY DESTINATION ${FITBENCH_PYTHON_INSTALL_DIR})
